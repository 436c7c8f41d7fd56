# cell -> station, every base period (core/link/idl/avteleop_msgs.idl is the DDS form)
# state: 0 far, 1 near, 2 engaged, 3 collision, 4 retreat, 5 stopped
std_msgs/Header header
uint64 session
uint64 counter
float64 stamp_s
uint8 state
bool feedback
float64 d
bool tool_valid
float64 tool_stamp_s
geometry_msgs/Point tool_position
geometry_msgs/Vector3 tool_velocity
geometry_msgs/Vector3 tool_acceleration
geometry_msgs/Vector3 force
geometry_msgs/Pose workpiece
uint64 workpiece_version
uint8 joints
float64[7] q
string<=95 reason
