# Tests of the campaign layer.
