# Sources of the io layer.
dragdem_layer(io SOURCES lammps_data.cpp lammps_dump.cpp table.cpp atomic_file.cpp checkpoint.cpp file_lock.cpp output_guard.cpp vtk.cpp
  DEPS dragdem_neighbor dragdem_integrate dragdem_core fmt::fmt ZLIB::ZLIB nlohmann_json::nlohmann_json)
