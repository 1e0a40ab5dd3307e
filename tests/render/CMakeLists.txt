# Tests of the render layer: dragdem snapshot on a tiny drag run, and the colour map.
dragdem_test(test_snapshot SOURCES test_snapshot.cpp LIBS dragdem_render dragdem_report dragdem_io)
add_dependencies(test_snapshot dragdem_cli)
