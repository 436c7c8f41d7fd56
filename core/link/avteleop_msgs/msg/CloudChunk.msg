# cell -> station: one chunk (at most 1024 points) of the cameras' cloud (core/link/idl/avteleop_msgs.idl)
# points, quantised: int16 x_mm, y_mm, z_mm (mm, base frame) and uint16 distance_dmm (0.1 mm to the
# modelled surfaces, saturated at 6.5535 m): 8 bytes a point
uint64 session
uint64 cloud
uint16 index
uint16 count
uint32 total_points
uint32 camera_points
sensor_msgs/PointCloud2 points
