dragdem_test(test_engine SOURCES test_engine.cpp test_kicks.cpp LIBS dragdem_run)
dragdem_test(test_exact_body SOURCES test_exact_body.cpp LIBS dragdem_run)
