avt_add_test(test_netft
  SOURCES test_netft.cpp
  DEPS avt::ati_netft_protocol)
