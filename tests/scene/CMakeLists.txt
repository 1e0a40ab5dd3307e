dragdem_test(test_scene SOURCES test_scene.cpp test_drag_end_to_end.cpp test_resume.cpp test_pour_resume.cpp test_run_length.cpp test_tile.cpp test_insert.cpp test_fields_bed.cpp test_fields_run.cpp LIBS dragdem_run)
dragdem_test(test_exact_run SOURCES test_exact_run.cpp LIBS dragdem_run)
add_dependencies(test_exact_run dragdem_cli)
# Frames are read back with Debian's meshio (python3-meshio), an independent reader.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
dragdem_test(test_frames SOURCES test_frames.cpp LIBS dragdem_run)
target_compile_definitions(test_frames PRIVATE DRAGDEM_PYTHON="${Python3_EXECUTABLE}" DRAGDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
