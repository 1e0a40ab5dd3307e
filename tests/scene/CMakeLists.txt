dragdem_test(test_scene SOURCES test_scene.cpp test_drag_end_to_end.cpp test_resume.cpp test_run_length.cpp test_tile.cpp LIBS dragdem_run)
