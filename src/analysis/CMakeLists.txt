# Sources of the analysis layer.
dragdem_layer(analysis SOURCES statistics.cpp fits.cpp DEPS dragdem_core)
