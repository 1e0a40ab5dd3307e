dragdem_test(test_neighbor SOURCES test_neighbor.cpp LIBS dragdem_neighbor)
