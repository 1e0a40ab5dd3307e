# Sources of the body layer: intruder shapes, their geometry and surface disks.
dragdem_layer(body SOURCES shapes.cpp surface_disks.cpp geometry.cpp exact_outline.cpp DEPS dragdem_core fmt::fmt)
