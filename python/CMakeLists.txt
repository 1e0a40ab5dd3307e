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
  list(APPEND DRAGDEM_PY_TEST_ENV ${DRAGDEM_PY_SANITIZER_ENV})  # the top CMakeLists.txt says why
  set_tests_properties(Python.Module PROPERTIES TIMEOUT 300 ENVIRONMENT "${DRAGDEM_PY_TEST_ENV}")
endif()
