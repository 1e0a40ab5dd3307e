# libFuzzer targets (clang only), enabled with -DDRAGDEM_FUZZ=ON. Use
# fuzz/run-fuzzers, which configures build/fuzz with the right flags:
#   CMAKE_CXX_COMPILER=clang++
#   CMAKE_CXX_FLAGS="-fsanitize=fuzzer-no-link,address,undefined ..."
# so that the libraries are instrumented for coverage and sanitizers, and
# links the targets below with -fsanitize=fuzzer (libFuzzer's main).
# See docs/fuzzing.md.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "DRAGDEM_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++")
endif()
if(NOT CMAKE_CXX_FLAGS MATCHES "fuzzer-no-link")
  message(WARNING "DRAGDEM_FUZZ: CMAKE_CXX_FLAGS lacks -fsanitize=fuzzer-no-link,address,undefined: "
                  "the libraries are not instrumented and the fuzzers will be nearly blind (use fuzz/run-fuzzers)")
endif()

# Debian's toml++ is a shared library built by gcc: uninstrumented, so the
# fuzzer would not see which TOML the parser accepts. The config fuzzer links
# its own copy of the config layer built with toml++ header-only (the same
# toml++ source, version 3.3.0, compiled into this library with the
# instrumentation). tests/fuzz_regressions replays the inputs against the
# real dragdem_config as well.
find_path(DRAGDEM_TOMLPP_INCLUDE toml++/toml.h REQUIRED)
add_library(dragdem_config_fuzz STATIC ${PROJECT_SOURCE_DIR}/src/config/config.cpp
            ${PROJECT_SOURCE_DIR}/src/config/cli_numbers.cpp)
target_include_directories(dragdem_config_fuzz PUBLIC ${PROJECT_SOURCE_DIR}/src ${DRAGDEM_TOMLPP_INCLUDE})
# Two known toml++ 3.3.0 bugs would otherwise stop the fuzzer within seconds,
# although Debian's release build of the library handles the same inputs
# (it throws toml::parse_error, which parse_config turns into dragdem::Error):
#  - is_non_ascii_horizontal_whitespace() reaches TOML_UNREACHABLE
#    (__builtin_unreachable) for U+00A1..U+0499 (e.g. 'é' after a blank):
#    upstream issue marzer/tomlplusplus#190; hence -fno-sanitize=unreachable;
#  - parser::parse_key() asserts on a control character after '[': a
#    debug-only assert(); hence NDEBUG, as in Debian's build.
# Examples of both are kept in fuzz/crashes/config/ (toml++-*), replayed by
# tests/fuzz_regressions against the real library.
target_compile_definitions(dragdem_config_fuzz PRIVATE TOML_HEADER_ONLY=1 NDEBUG)
target_compile_options(dragdem_config_fuzz PRIVATE -fno-sanitize=unreachable)
target_link_libraries(dragdem_config_fuzz PUBLIC dragdem_integrate dragdem_contact dragdem_core fmt::fmt
                      PRIVATE dragdem_options)

function(dragdem_fuzzer name)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE ${ARGN} dragdem_options)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

dragdem_fuzzer(fuzz_config dragdem_config_fuzz)
dragdem_fuzzer(fuzz_checkpoint dragdem_io)
dragdem_fuzzer(fuzz_lammps_data dragdem_io)
dragdem_fuzzer(fuzz_cli_numbers dragdem_config_fuzz)

# Writes the checkpoint seeds of corpus/checkpoint/ (an ordinary program).
add_executable(make_checkpoint_seeds make_checkpoint_seeds.cpp)
target_link_libraries(make_checkpoint_seeds PRIVATE dragdem_io dragdem_options)
