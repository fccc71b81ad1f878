radcal_add_test(radcal_core_test SOURCES time_test.cpp LIBS radcal_core)
