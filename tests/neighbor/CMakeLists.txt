# Tests of the neighbor layer.
