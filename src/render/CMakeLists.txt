# The render layer: PNG snapshots of a run's state around the intruder
# (dragdem snapshot), drawn with cairo.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
dragdem_layer(render SOURCES snapshot.cpp
  DEPS dragdem_run dragdem_observe dragdem_config dragdem_scene dragdem_body dragdem_io dragdem_core PkgConfig::CAIRO fmt::fmt nlohmann_json::nlohmann_json)
