dragdem_layer(observe SOURCES intruder_probe.cpp DEPS dragdem_scene dragdem_engine dragdem_core)
