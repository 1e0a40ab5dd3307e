# Replays every input kept by the fuzzers (fuzz/crashes/<target>/) through
# the three fuzzed entry points, with the fuzzers' own checks (fuzz/oracles.hpp).
dragdem_test(test_fuzz_regressions SOURCES test_fuzz_regressions.cpp LIBS dragdem_config dragdem_io)
target_include_directories(test_fuzz_regressions PRIVATE ${PROJECT_SOURCE_DIR}/fuzz)
target_compile_definitions(test_fuzz_regressions PRIVATE DRAGDEM_FUZZ_CRASHES="${PROJECT_SOURCE_DIR}/fuzz/crashes")
