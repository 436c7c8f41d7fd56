# org.avteleop.kuka.rsi and what it is built from: the RSI telegrams, the PC's side (the network
# thread) and the controller's side (the simulator behind `avteleop-sim rsi`), one library that
# the plugin, the simulator, the tests, the fuzz target and the benchmark share.
add_library(avt_kuka_rsi_protocol STATIC src/rsi_telegram.cpp src/rsi_client.cpp src/rsi_simulator.cpp)
add_library(avt::kuka_rsi_protocol ALIAS avt_kuka_rsi_protocol)
target_include_directories(avt_kuka_rsi_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(avt_kuka_rsi_protocol PUBLIC avt::base avt::plugins_common Threads::Threads)
avt_set_warnings(avt_kuka_rsi_protocol)

avteleop_add_plugin(avt_kuka_rsi SOURCES kuka_rsi_plugin.cpp OUTPUT_DIRECTORY ${AVT_PLUGIN_OUTPUT_DIR})
target_link_libraries(avt_kuka_rsi PRIVATE avt::kuka_rsi_protocol avt::kinematics avt::plugins_common)
avt_set_warnings(avt_kuka_rsi)
install(TARGETS avt_kuka_rsi LIBRARY DESTINATION lib/avteleop/plugins)
install(DIRECTORY robot/ DESTINATION share/avteleop/kuka_rsi)
