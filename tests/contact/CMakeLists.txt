# Tests of the contact layer.
