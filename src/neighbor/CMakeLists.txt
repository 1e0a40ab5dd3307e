dragdem_layer(neighbor SOURCES verlet_list.cpp DEPS dragdem_contact dragdem_core)
