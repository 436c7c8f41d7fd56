# station -> cell, every stylus period (core/link/idl/avteleop_msgs.idl is the DDS form)
std_msgs/Header header
uint64 session
uint64 counter
float64 stamp_s
bool stylus_read
bool stylus_finite
float64 stylus_stamp_s
geometry_msgs/Point stylus
bool deadman
float64 speed_factor
uint32 aborts
uint32 resets
uint32 reregisters
uint32 clouds_received
uint32 cloud_chunks_lost
uint32 status_queue_us
