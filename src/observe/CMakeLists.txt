dragdem_layer(observe SOURCES intruder_probe.cpp recorder.cpp contact_forces.cpp bed_drift.cpp coarse_grain.cpp DEPS dragdem_analysis dragdem_io dragdem_scene dragdem_engine dragdem_core)
