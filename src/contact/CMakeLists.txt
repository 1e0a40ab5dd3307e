dragdem_layer(contact SOURCES hertz_history.cpp hertz_batch.cpp entry_kernel.cpp contact_time.cpp DEPS dragdem_core)
# -fno-trapping-math lets the branch-free law be vectorised (selects instead
# of jumps). It changes no value, only whether FP exception flags may be
# raised by lanes whose results are discarded; the LAMMPS fixture tests and
# the regression hash check the bits.
set_source_files_properties(hertz_batch.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math")
