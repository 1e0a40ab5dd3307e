dragdem_layer(engine SOURCES engine.cpp exact_body.cpp DEPS dragdem_body dragdem_neighbor dragdem_integrate dragdem_contact dragdem_core)
