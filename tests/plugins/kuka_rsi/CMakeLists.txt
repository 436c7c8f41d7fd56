avt_add_test(test_kuka_rsi
  SOURCES test_rsi_telegram.cpp test_kuka_rsi.cpp
  DEPS avt::kuka_rsi_protocol)
