avt_add_test(test_treatment SOURCES test_treatment_map.cpp DEPS avt::treatment)
