dragdem_layer(integrate SOURCES velocity_verlet.cpp DEPS dragdem_core)
