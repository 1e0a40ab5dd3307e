# Tests of the body layer.
dragdem_test(test_body SOURCES test_shapes.cpp test_exact_outline.cpp LIBS dragdem_body)
