dragdem_layer(core SOURCES particles.cpp printable.cpp DEPS fmt::fmt OpenMP::OpenMP_CXX)
target_compile_definitions(dragdem_core PUBLIC DRAGDEM_VERSION="${PROJECT_VERSION}")
