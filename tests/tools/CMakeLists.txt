# The Python tools (tools/), tested with the standard library's unittest.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME Tools.ReplicaCheck COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_replica_check.py)
add_test(NAME Tools.FiniteSize COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_finite_size.py)
add_test(NAME Tools.SeriesTrend COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_series_trend.py)
add_test(NAME Tools.SurfaceCompare COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_surface_compare.py)
add_test(NAME Tools.BoxCompare COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_box_compare.py)
add_test(NAME Tools.PlacementCompare COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_placement_compare.py)
add_test(NAME Tools.ContactDecay COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_contact_decay.py)
add_test(NAME Tools.FieldsMap COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_fields_map.py)
# bed-drift reads checkpoints with the dragdem module: the build's, as Python.Module uses it.
add_test(NAME Tools.BedDrift COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/test_bed_drift.py)
set_tests_properties(Tools.BedDrift PROPERTIES ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;${DRAGDEM_PY_SANITIZER_ENV}")
# `dragdem sweep --slurm` against a real Slurm (munged, slurmctld and slurmd
# started by the script, one node on localhost): exit 77 where it cannot
# run (not root, no Slurm and no apt), which CTest counts as skipped. It runs
# beside the other tests: it asserts what Slurm did, never how fast, and a
# slower case only outlasts its 1-minute limit by more. Its COST starts it
# first on a fresh build too, which has no timings to order the tests by.
if(DRAGDEM_SLURM_TEST)
  add_test(NAME Tools.SlurmTest COMMAND ${PROJECT_SOURCE_DIR}/tools/slurm-test $<TARGET_FILE:dragdem_cli>)
  set_tests_properties(Tools.SlurmTest PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900 COST 1000 LABELS slurm)
endif()
