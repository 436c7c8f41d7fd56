# cell -> station: one chunk (at most 512 points) of the cameras' cloud (core/link/idl/avteleop_msgs.idl)
# points: float32 x, y, z (m, base frame) and distance (m to the modelled surfaces)
uint64 session
uint64 cloud
uint16 index
uint16 count
uint32 total_points
uint32 camera_points
sensor_msgs/PointCloud2 points
