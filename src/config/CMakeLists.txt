dragdem_layer(config SOURCES cli_numbers.cpp config.cpp time_step.cpp DEPS dragdem_body dragdem_integrate dragdem_contact dragdem_core tomlplusplus::tomlplusplus fmt::fmt)
