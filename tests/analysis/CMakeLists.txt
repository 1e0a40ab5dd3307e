# Tests of the analysis layer.
dragdem_test(test_statistics SOURCES test_statistics.cpp LIBS dragdem_analysis)
