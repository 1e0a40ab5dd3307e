# The Python tools (tools/), tested with the standard library's unittest.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME Tools.ReplicaCheck COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_replica_check.py)
add_test(NAME Tools.FiniteSize COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_finite_size.py)
