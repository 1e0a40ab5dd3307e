dragdem_layer(campaign SOURCES adopt.cpp campaign.cpp case_lock.cpp database.cpp estimate.cpp process.cpp records.cpp reuse.cpp slurm.cpp slurm_script.cpp slurm_task.cpp sweep.cpp
  DEPS dragdem_run dragdem_config dragdem_io dragdem_core SQLite::SQLite3)
