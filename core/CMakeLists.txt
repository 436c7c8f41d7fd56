# One target per module, dependencies flow downwards only:
#   base  <-  config
#   base  <-  kinematics
#   base  <-  geometry
add_subdirectory(base)
add_subdirectory(config)
add_subdirectory(kinematics)
add_subdirectory(geometry)
