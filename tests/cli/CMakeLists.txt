dragdem_test(test_cli SOURCES test_cli.cpp LIBS dragdem_io)
add_dependencies(test_cli dragdem_cli)
dragdem_test(test_run_reliability SOURCES test_run_reliability.cpp LIBS dragdem_io)
add_dependencies(test_run_reliability dragdem_cli)
