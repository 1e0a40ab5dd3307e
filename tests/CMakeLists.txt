find_package(GTest REQUIRED)
include(GoogleTest)

# The bed cache the tiny scene tests share (DRAGDEM_TEST_BEDS): ctest runs each
# test as its own process, and each would otherwise pour the same beds again.
# The fixture empties it at the start of every ctest run, so that no bed
# outlives a change to the code that pours it.
set(DRAGDEM_TEST_BEDS "${PROJECT_BINARY_DIR}/test-beds")
add_test(NAME TestBeds.StartEmpty COMMAND ${CMAKE_COMMAND} -E rm -rf "${DRAGDEM_TEST_BEDS}")
set_tests_properties(TestBeds.StartEmpty PROPERTIES FIXTURES_SETUP test_beds)

# dragdem_test(NAME SOURCES a.cpp... LIBS dragdem_<layer>...) builds one
# GoogleTest executable against the layers it tests and registers its tests
# with CTest. Tests find fixtures via DRAGDEM_FIXTURES, examples via
# DRAGDEM_EXAMPLES, the command-line program via DRAGDEM_CLI and the shared
# bed cache via DRAGDEM_TEST_BEDS.
function(dragdem_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} dragdem_options GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    DRAGDEM_FIXTURES="${PROJECT_SOURCE_DIR}/tests/fixtures"
    DRAGDEM_EXAMPLES="${PROJECT_SOURCE_DIR}/examples"
    DRAGDEM_CLI="$<TARGET_FILE:dragdem_cli>"
    DRAGDEM_TEST_BEDS="${DRAGDEM_TEST_BEDS}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600 FIXTURES_REQUIRED test_beds)
endfunction()

add_subdirectory(core)
add_subdirectory(contact)
add_subdirectory(neighbor)
add_subdirectory(body)
add_subdirectory(engine)
add_subdirectory(observe)
add_subdirectory(scene)
add_subdirectory(io)
add_subdirectory(analysis)
add_subdirectory(cli)
add_subdirectory(campaign)
add_subdirectory(report)
add_subdirectory(render)
add_subdirectory(fuzz_regressions)
add_subdirectory(tools)
