// The seam's messages (avt/cell/link.h) to and from their DDS types (idl/avteleop_msgs.idl), and
// the checks a message from the network passes before a site sees it. Private to avt::link.
#pragma once

#include <cstdint>

#include "avt/cell/link.h"
#include "avteleop_msgs.h"

namespace avt::link::wire {

// The most joints CellStatus carries.
inline constexpr int kMaxJoints = 7;

void ToWire(const cell::OperatorCommand& in, uint64_t session, double wall_s, avteleop_msgs_msg_dds__OperatorCommand_* out);
void ToWire(const cell::CellFeedback& in, uint64_t session, double wall_s, avteleop_msgs_msg_dds__CellStatus_* out);

// False (and `why` says which field) when the message must not reach the site.
bool FromWire(const avteleop_msgs_msg_dds__OperatorCommand_& in, cell::OperatorCommand* out, const char** why);
bool FromWire(const avteleop_msgs_msg_dds__CellStatus_& in, cell::CellFeedback* out, const char** why);

// The ROS 2 stamp of a wall-clock time in seconds.
builtin_interfaces_msg_dds__Time_ Stamp(double wall_s);

}  // namespace avt::link::wire
