# Sources of the analysis layer.
dragdem_layer(analysis SOURCES statistics.cpp DEPS dragdem_core)
