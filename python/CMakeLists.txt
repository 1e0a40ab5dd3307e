# The Python package `dragdem`, laid out in ${CMAKE_CURRENT_BINARY_DIR} so that
# PYTHONPATH=<build>/python finds it: dragdem/__init__.py (the pandas layer,
# copied from here) and dragdem/_core*.so (the bindings).
if(NOT pybind11_FOUND OR NOT Python3_Development.Module_FOUND)
  message(FATAL_ERROR "DRAGDEM_BUILD_PYTHON needs pybind11 and the Python headers (Debian: pybind11-dev, python3-dev; "
                      "`make python` installs them), or -DDRAGDEM_BUILD_PYTHON=OFF")
endif()
pybind11_add_module(dragdem_python
  module.cpp bind_config.cpp bind_run.cpp bind_engine.cpp bind_results.cpp)
set_target_properties(dragdem_python PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/dragdem)
target_link_libraries(dragdem_python PRIVATE dragdem_run dragdem_campaign dragdem_report dragdem_options)

file(GLOB DRAGDEM_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/dragdem/*.py)
foreach(src IN LISTS DRAGDEM_PY_SOURCES)
  get_filename_component(name ${src} NAME)
  configure_file(${src} ${CMAKE_CURRENT_BINARY_DIR}/dragdem/${name} COPYONLY)
endforeach()

if(DRAGDEM_BUILD_TESTS)
  add_test(NAME Python.Module
           COMMAND ${Python3_EXECUTABLE} -m pytest ${PROJECT_SOURCE_DIR}/tests/python -q -p no:cacheprovider
           WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set(DRAGDEM_PY_TEST_ENV "PYTHONPATH=${CMAKE_CURRENT_BINARY_DIR}" "DRAGDEM_CLI=$<TARGET_FILE:dragdem_cli>")
  if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=[^ ]*address")
    # Under the sanitizers (the asan preset), Python, which is not built with
    # them, must load the ASan runtime first (LD_PRELOAD), and libstdc++ with
    # it: loaded later, its __cxa_throw escapes ASan's interceptor, and the
    # first C++ exception aborts ("CHECK failed: real___cxa_throw"). The
    # interpreter keeps its own allocations until exit: no leak check here.
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so
                    OUTPUT_VARIABLE DRAGDEM_LIBASAN OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libstdc++.so
                    OUTPUT_VARIABLE DRAGDEM_LIBSTDCXX OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND DRAGDEM_PY_TEST_ENV "LD_PRELOAD=${DRAGDEM_LIBASAN} ${DRAGDEM_LIBSTDCXX}" "ASAN_OPTIONS=detect_leaks=0")
  endif()
  set_tests_properties(Python.Module PROPERTIES TIMEOUT 300 ENVIRONMENT "${DRAGDEM_PY_TEST_ENV}")
endif()
