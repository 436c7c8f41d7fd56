avt_add_test(test_kuka_rsi
  SOURCES test_rsi_telegram.cpp test_kuka_rsi.cpp
  DEPS avt::kuka_rsi_protocol)
# both drivers through the plugin host, against their simulators
avt_add_test(test_device_plugins
  SOURCES test_kuka_rsi_plugin.cpp
  DEPS avt::plugin_host avt::config avt::kuka_rsi_protocol avt::ati_netft_protocol)
add_dependencies(test_device_plugins avt_kuka_rsi avt_ati_netft)
