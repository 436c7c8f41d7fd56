avt_add_test(test_app SOURCES test_assets.cpp test_cli.cpp test_scenarios.cpp test_report.cpp test_snapshot.cpp test_gui.cpp test_stop.cpp
  test_treatment.cpp DEPS avt::app)
# the CLI tests run the real executable
add_dependencies(test_app avteleop test_plugin_activate_hang)
target_compile_definitions(test_app PRIVATE AVT_EXECUTABLE="$<TARGET_FILE:avteleop>")

# the two programs in network namespaces, joined by avt-wire (tests/link), where DDS is built
if(TARGET avt_link)
  avt_add_test(test_sites SOURCES test_sites.cpp DEPS avt::render avt::safety avt::record)
  add_dependencies(test_sites avteleop avt-wire)
  # two real-time programs on 2 cores: alone, so neither they nor the wall-clock GUI tests starve
  set_tests_properties(test_sites PROPERTIES RUN_SERIAL TRUE)
  # the link secured (DDS Security) against three intruders, in network namespaces, a capture
  avt_add_test(test_link_security SOURCES test_link_security.cpp DEPS avt::base)
  add_dependencies(test_link_security avteleop link_intruder rogue_access_control)
  set_tests_properties(test_link_security PROPERTIES RUN_SERIAL TRUE)
  # an independent DDS (Fast DDS, ROS 2's default) reads the cell and drives it
  avt_add_test(test_fastdds SOURCES test_fastdds.cpp DEPS avt::base)
  add_dependencies(test_fastdds avteleop)
  if(TARGET fastdds_peer)
    add_dependencies(test_fastdds fastdds_peer)
  endif()
  set_tests_properties(test_fastdds PROPERTIES RUN_SERIAL TRUE)
endif()

# the robot site on the KUKA RSI and Net F/T drivers against avteleop-sim: real-time, alone
avt_add_test(test_drivers SOURCES test_drivers.cpp DEPS avt::base)
add_dependencies(test_drivers avteleop avteleop-sim avt_kuka_rsi avt_ati_netft)
set_tests_properties(test_drivers PROPERTIES RUN_SERIAL TRUE)
