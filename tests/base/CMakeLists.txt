avt_add_test(test_base SOURCES test_triple_buffer.cpp test_input_file.cpp test_trig.cpp DEPS avt::base Threads::Threads)
