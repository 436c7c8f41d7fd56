/* Pins the layout of every public struct of the plugin ABI (LP64: x86-64, aarch64). A change here
 * breaks every plugin built before it: it must come with a new major version or a new extension
 * id. Included from C11, C++17 and C++20 translation units. */
#ifndef AVT_TEST_ABI_LAYOUT_H
#define AVT_TEST_ABI_LAYOUT_H

#include <stddef.h>

#include "avt/abi.h"

#ifdef __cplusplus
#define AVT_STATIC_ASSERT(c, m) static_assert(c, m)
#else
#define AVT_STATIC_ASSERT(c, m) _Static_assert(c, m)
#endif

#define AVT_PIN_SIZE(type, size) AVT_STATIC_ASSERT(sizeof(type) == (size), "layout of " #type " changed")
#define AVT_PIN_OFFSET(type, member, offset) \
  AVT_STATIC_ASSERT(offsetof(type, member) == (offset), "offset of " #type "." #member " changed")

AVT_PIN_SIZE(avt_version_t, 12);
AVT_PIN_SIZE(avt_pose_t, 56);
AVT_PIN_SIZE(avt_plugin_entry_t, 40);
AVT_PIN_OFFSET(avt_plugin_entry_t, abi_version, 0);
AVT_PIN_OFFSET(avt_plugin_entry_t, get_factory, 32);
AVT_PIN_SIZE(avt_plugin_factory_t, 24);
AVT_PIN_SIZE(avt_plugin_descriptor_t, 64);
AVT_PIN_OFFSET(avt_plugin_descriptor_t, abi_version, 0);
AVT_PIN_OFFSET(avt_plugin_descriptor_t, kind, 56);
AVT_PIN_SIZE(avt_host_t, 56);
AVT_PIN_OFFSET(avt_host_t, abi_version, 0);
AVT_PIN_OFFSET(avt_host_t, get_extension, 48);
AVT_PIN_SIZE(avt_plugin_t, 64);
AVT_PIN_OFFSET(avt_plugin_t, update, 48);
AVT_PIN_SIZE(avt_update_context_t, 32);
AVT_PIN_OFFSET(avt_update_context_t, struct_size, 0);
AVT_PIN_OFFSET(avt_update_context_t, period_s, 24);

AVT_PIN_SIZE(avt_joint_state_t, 152);
AVT_PIN_OFFSET(avt_joint_state_t, struct_size, 0);
AVT_PIN_OFFSET(avt_joint_state_t, q, 16);
AVT_PIN_OFFSET(avt_joint_state_t, q_dot, 80);
AVT_PIN_OFFSET(avt_joint_state_t, flags, 144);
AVT_PIN_SIZE(avt_joint_command_t, 144);
AVT_PIN_OFFSET(avt_joint_command_t, q_dot_c, 80);
AVT_PIN_SIZE(avt_wrench_sample_t, 72);
AVT_PIN_OFFSET(avt_wrench_sample_t, force, 24);
AVT_PIN_SIZE(avt_haptic_state_t, 96);
AVT_PIN_OFFSET(avt_haptic_state_t, stylus, 16);
AVT_PIN_SIZE(avt_haptic_limits_t, 88);
AVT_PIN_SIZE(avt_depth_intrinsics_t, 64);
AVT_PIN_SIZE(avt_depth_frame_t, 40);
AVT_PIN_OFFSET(avt_depth_frame_t, depth_m, 32);
AVT_PIN_SIZE(avt_controller_input_t, 240);
AVT_PIN_OFFSET(avt_controller_input_t, reference_stamp_s, 232);
AVT_PIN_OFFSET(avt_controller_input_t, robot, 16);
AVT_PIN_OFFSET(avt_controller_input_t, p_ref, 168);
AVT_PIN_OFFSET(avt_controller_input_t, n, 200);
AVT_PIN_SIZE(avt_controller_output_t, 512);
AVT_PIN_OFFSET(avt_controller_output_t, p_ref_used, 480);
AVT_PIN_OFFSET(avt_controller_output_t, q_ddot_level, 288);
AVT_PIN_OFFSET(avt_controller_output_t, command, 8);
AVT_PIN_OFFSET(avt_controller_output_t, reason, 160);

AVT_PIN_SIZE(avt_plugin_robot_t, 24);
AVT_PIN_SIZE(avt_plugin_wrench_t, 8);
AVT_PIN_SIZE(avt_plugin_haptic_t, 24);
AVT_PIN_SIZE(avt_plugin_depth_t, 32);
AVT_PIN_SIZE(avt_plugin_controller_t, 8);
AVT_PIN_SIZE(avt_host_log_t, 8);
AVT_PIN_SIZE(avt_host_clock_t, 16);
AVT_PIN_SIZE(avt_host_params_t, 56);
AVT_PIN_SIZE(avt_host_thread_check_t, 16);
AVT_PIN_SIZE(avt_host_cell_state_t, 16);
AVT_PIN_SIZE(avt_sim_hand_t, 56);
AVT_PIN_OFFSET(avt_sim_hand_t, position, 8);
AVT_PIN_SIZE(avt_host_sim_operator_t, 8);
AVT_PIN_SIZE(avt_sim_object_t, 96);
AVT_PIN_OFFSET(avt_sim_object_t, size, 16);
AVT_PIN_OFFSET(avt_sim_object_t, X_B, 40);
AVT_PIN_SIZE(avt_host_sim_scene_t, 24);

#endif
