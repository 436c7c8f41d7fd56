if(TARGET avt_pcd)
  avt_add_test(test_pcd SOURCES test_pcd_io.cpp DEPS avt::pcd avt::vision avt::base)
endif()
