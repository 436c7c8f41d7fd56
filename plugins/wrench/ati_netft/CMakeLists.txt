# org.avteleop.ati.netft and what it is built from: RDT's requests and records, the host's client
# (the receiving thread) and the sensor's side (the simulator behind `avteleop-sim netft`).
add_library(avt_ati_netft_protocol STATIC src/rdt.cpp src/netft.cpp)
add_library(avt::ati_netft_protocol ALIAS avt_ati_netft_protocol)
target_include_directories(avt_ati_netft_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(avt_ati_netft_protocol PUBLIC avt::base avt::plugins_common Threads::Threads)
avt_set_warnings(avt_ati_netft_protocol)

avteleop_add_plugin(avt_ati_netft SOURCES netft_plugin.cpp OUTPUT_DIRECTORY ${AVT_PLUGIN_OUTPUT_DIR})
target_link_libraries(avt_ati_netft PRIVATE avt::ati_netft_protocol)
avt_set_warnings(avt_ati_netft)
install(TARGETS avt_ati_netft LIBRARY DESTINATION lib/avteleop/plugins)
