cmake_minimum_required(VERSION 3.22)
project(dragdem VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(DRAGDEM_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(DRAGDEM_BUILD_BENCH "Build the benchmarks" ${PROJECT_IS_TOP_LEVEL})
option(DRAGDEM_WERROR "Treat warnings as errors" OFF)
# The real-Slurm test starts daemons and waits on Slurm's clock; the sanitizer suite leaves it to
# the release suite, where its timings hold.
option(DRAGDEM_SLURM_TEST "Register tools/slurm-test (a real local Slurm) as a test" ON)

find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(ZLIB REQUIRED)
find_package(SQLite3 REQUIRED)

# Warnings and floating-point rules for our own targets only (no global flags).
# -ffp-contract=off: no fused multiply-add, so results match LAMMPS's Debian
# build bit for bit and do not depend on -march. -fno-math-errno changes no
# value; it lets sqrt be vectorised (errno is never read).
add_library(dragdem_options INTERFACE)
target_compile_options(dragdem_options INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion
  -ffp-contract=off -fno-fast-math -fno-math-errno
  $<$<BOOL:${DRAGDEM_WERROR}>:-Werror>)

# Each layer in src/ is its own static library dragdem_<layer> that links only
# the layers below it, so the build enforces the one-way data flow.
# `dragdem` is everything together.
add_subdirectory(src)

# The Python module (python/): pybind11 over the same static libraries, which
# must then be position-independent code to go into a shared object.
# It is built for the first of $DRAGDEM_PYTHON, python3 on PATH and Debian's
# /usr/bin/python3 that imports numpy: a python3 earlier on PATH (pyenv) may
# lack Debian's python3-numpy and python3-pandas, as docs/analysis.md says of
# matplotlib.
if(NOT Python3_EXECUTABLE)
  find_program(DRAGDEM_PATH_PYTHON NAMES python3)
  foreach(py IN ITEMS $ENV{DRAGDEM_PYTHON} ${DRAGDEM_PATH_PYTHON} /usr/bin/python3)
    execute_process(COMMAND ${py} -c "import numpy" RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
    if(rc EQUAL 0)
      set(Python3_EXECUTABLE ${py} CACHE FILEPATH "The Python interpreter the module is built for")
      break()
    endif()
  endforeach()
endif()
find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
find_package(pybind11 CONFIG QUIET)
set(DRAGDEM_PYTHON_DEFAULT OFF)
if(pybind11_FOUND AND Python3_Development.Module_FOUND)
  set(DRAGDEM_PYTHON_DEFAULT ON)
endif()
option(DRAGDEM_BUILD_PYTHON "Build the Python module dragdem (python/)" ${DRAGDEM_PYTHON_DEFAULT})
if(DRAGDEM_BUILD_PYTHON)
  get_target_property(layers dragdem INTERFACE_LINK_LIBRARIES)
  set_target_properties(${layers} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endif()

add_executable(dragdem_cli apps/dragdem/main.cpp)
set_target_properties(dragdem_cli PROPERTIES OUTPUT_NAME dragdem)
target_link_libraries(dragdem_cli PRIVATE dragdem_run dragdem_campaign dragdem_report dragdem_render dragdem_options CLI11::CLI11)

# What a Python process needs to import this build's module (python/ and the
# tools' tests): under the sanitizers (the asan preset) Python, which is not
# built with them, must load the ASan runtime first (LD_PRELOAD), and libstdc++
# with it: loaded later, its __cxa_throw escapes ASan's interceptor, and the
# first C++ exception aborts ("CHECK failed: real___cxa_throw"). The
# interpreter keeps its own allocations until exit: no leak check there.
set(DRAGDEM_PY_SANITIZER_ENV "")
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=[^ ]*address")
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                  OUTPUT_VARIABLE DRAGDEM_LIBASAN OUTPUT_STRIP_TRAILING_WHITESPACE)
  execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so
                  OUTPUT_VARIABLE DRAGDEM_LIBSTDCXX OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(DRAGDEM_PY_SANITIZER_ENV "LD_PRELOAD=${DRAGDEM_LIBASAN} ${DRAGDEM_LIBSTDCXX}" "ASAN_OPTIONS=detect_leaks=0")
endif()

if(DRAGDEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(DRAGDEM_BUILD_PYTHON)
  add_subdirectory(python)  # after enable_testing(): it registers the pytest suite
endif()
if(DRAGDEM_BUILD_BENCH)
  add_subdirectory(bench)
endif()

option(DRAGDEM_FUZZ "Build the libFuzzer targets (clang)" OFF)
if(DRAGDEM_FUZZ)
  add_subdirectory(fuzz)
endif()
