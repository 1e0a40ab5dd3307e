# Tests of the report layer: analyze and plot on a synthetic campaign database.
dragdem_test(test_report SOURCES test_report.cpp LIBS dragdem_report dragdem_body SQLite::SQLite3)
add_dependencies(test_report dragdem_cli)
