# Sources of the analysis layer.
dragdem_layer(analysis SOURCES statistics.cpp steady_window.cpp fits.cpp DEPS dragdem_core)
