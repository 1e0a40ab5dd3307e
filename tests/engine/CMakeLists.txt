dragdem_test(test_engine SOURCES test_engine.cpp test_kicks.cpp LIBS dragdem_run)
