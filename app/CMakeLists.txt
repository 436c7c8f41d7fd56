# The host application. Its logic lives in avt_app (tested directly); main.cpp is the command line.
add_library(avt_app STATIC src/assets.cpp src/reach_study.cpp src/cell_run.cpp src/report.cpp
  src/scene.cpp src/snapshot.cpp src/platform.cpp src/platform_glfw.cpp src/gui.cpp src/xr_view.cpp src/scenario_scene.cpp src/replay.cpp
  src/treatment_run.cpp src/treatment_view.cpp src/treatment_finish.cpp)
add_library(avt::app ALIAS avt_app)
target_include_directories(avt_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(avt_app PUBLIC avt::config avt::kinematics avt::geometry avt::plugin_host avt::control avt::plot avt::safety avt::haptics avt::render avt::vision avt::cell avt::record avt::mcap avt::xr avt::treatment
  PRIVATE avt::third_party::glfw3 avt::third_party::imgui avt::third_party::openxr avt::third_party::stb)
avt_set_warnings(avt_app)
# the recorder of depth frames (PCD, avt::pcd) where PCL's I/O is there
if(TARGET avt_pcd)
  target_link_libraries(avt_app PRIVATE avt::pcd)
  target_compile_definitions(avt_app PRIVATE AVT_HAVE_PCD=1)
endif()

# the two sites as two programs (avteleop cell / station) where the DDS link is built
if(TARGET avt_link)
  target_sources(avt_app PRIVATE src/sites.cpp)
  target_link_libraries(avt_app PUBLIC avt::link)
  target_compile_definitions(avt_app PUBLIC AVT_HAVE_DDS=1)
endif()

add_executable(avteleop src/main.cpp)
target_link_libraries(avteleop PRIVATE avt::app)
avt_set_warnings(avteleop)
# the plugins the build makes are part of what `avteleop` runs with
add_dependencies(avteleop avt_template_robot avt_controller_task_priority avt_robot_sim avt_wrench_sim avt_haptic_sim
  avt_kuka_rsi avt_ati_netft
  avt_depth_sim)
foreach(optional avt_depth_pcd avt_depth_freenect)
  if(TARGET ${optional})
    add_dependencies(avteleop ${optional})
  endif()
endforeach()
install(TARGETS avteleop RUNTIME DESTINATION bin)

# avteleop-sim: the robot site's devices on the wire (KUKA RSI, ATI Net F/T), for a site without
# hardware and for the drivers' tests
add_executable(avteleop-sim sim/avteleop_sim.cpp)
target_link_libraries(avteleop-sim PRIVATE avt::config avt::kinematics avt::geometry avt::kuka_rsi_protocol
  avt::ati_netft_protocol avt::plugins_common)
avt_set_warnings(avteleop-sim)
install(TARGETS avteleop-sim RUNTIME DESTINATION bin)
