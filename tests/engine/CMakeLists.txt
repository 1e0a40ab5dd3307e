dragdem_test(test_engine SOURCES test_engine.cpp LIBS dragdem_run)
