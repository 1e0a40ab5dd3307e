dragdem_layer(report SOURCES report.cpp DEPS dragdem_analysis dragdem_io dragdem_core)
