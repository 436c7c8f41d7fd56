avt_add_test(test_config SOURCES test_document.cpp test_cell_config.cpp DEPS avt::config)
