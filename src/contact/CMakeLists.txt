dragdem_layer(contact SOURCES hertz_history.cpp DEPS dragdem_core)
