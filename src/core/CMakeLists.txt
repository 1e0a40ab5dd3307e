dragdem_layer(core SOURCES particles.cpp DEPS fmt::fmt OpenMP::OpenMP_CXX)
