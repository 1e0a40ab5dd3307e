dragdem_test(test_printable SOURCES test_printable.cpp LIBS dragdem_core)
