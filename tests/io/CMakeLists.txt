# Tests of the io layer.
dragdem_test(test_io SOURCES test_atomic_file.cpp test_table.cpp test_lammps_data.cpp test_lammps_dump.cpp test_checkpoint.cpp LIBS dragdem_io)
