dragdem_layer(run SOURCES drag_run.cpp bed.cpp bed_cache.cpp engine_setup.cpp frames.cpp run_checks.cpp run_dir.cpp run_length.cpp progress.cpp stop.cpp export_lammps.cpp
  DEPS dragdem_observe dragdem_scene dragdem_analysis dragdem_config dragdem_io dragdem_engine dragdem_core)
