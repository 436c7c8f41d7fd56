# Device and controller plugins, one folder each: plugins/<kind>/<name>/. They are built into
# ${AVT_PLUGIN_OUTPUT_DIR} (build/lib/avteleop/plugins/).
file(MAKE_DIRECTORY ${AVT_PLUGIN_OUTPUT_DIR})

add_subdirectory(sdk)
add_subdirectory(common)
add_subdirectory(controller/task_priority)
add_subdirectory(robot/sim)
add_subdirectory(robot/kuka_rsi)
add_subdirectory(wrench/sim)
add_subdirectory(wrench/ati_netft)
add_subdirectory(haptic/sim)
add_subdirectory(haptic/openhaptics)
add_subdirectory(depth/sim)
add_subdirectory(depth/freenect)
add_subdirectory(depth/pcd)
