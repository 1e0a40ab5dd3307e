# Tests of the analysis layer.
dragdem_test(test_statistics SOURCES test_statistics.cpp LIBS dragdem_analysis)
dragdem_test(test_fits SOURCES test_fits.cpp LIBS dragdem_analysis)
