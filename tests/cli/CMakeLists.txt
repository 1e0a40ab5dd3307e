dragdem_test(test_cli SOURCES test_cli.cpp LIBS dragdem_io)
add_dependencies(test_cli dragdem_cli)
