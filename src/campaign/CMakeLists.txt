dragdem_layer(campaign SOURCES sweep.cpp DEPS dragdem_run dragdem_config dragdem_io dragdem_core)
