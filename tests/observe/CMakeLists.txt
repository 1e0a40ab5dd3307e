dragdem_test(test_bed_drift SOURCES test_bed_drift.cpp LIBS dragdem_observe)
