# One target per module, dependencies flow downwards only:
#   base  <-  config
#   base  <-  kinematics
#   base  <-  geometry
#   base, config, abi  <-  plugin_host
#   kinematics  <-  control
#   base  <-  safety
#   geometry  <-  haptics
#   geometry  <-  render
#   geometry  <-  vision
#   vision  <-  pcd (PCL I/O inside, optional)
#   plugin_host, kinematics, control, safety, haptics, vision, render  <-  cell (the period pipeline)
#   base, cell  <-  link (the seam on DDS, optional)
#   mcap (the MCAP format and CDR; no module)
#   mcap, base, cell  <-  record (runs as MCAP)
#   xr (the headset through OpenXR; no module)
#   geometry  <-  treatment (the treatment map, off the loop)
add_subdirectory(base)
add_subdirectory(abi)
add_subdirectory(plugin_host)
add_subdirectory(config)
add_subdirectory(kinematics)
add_subdirectory(geometry)
add_subdirectory(control)
add_subdirectory(safety)
add_subdirectory(haptics)
add_subdirectory(render)
add_subdirectory(vision)
add_subdirectory(pcd)
add_subdirectory(plot)
add_subdirectory(cell)
add_subdirectory(link)
add_subdirectory(mcap)
add_subdirectory(record)
add_subdirectory(xr)
add_subdirectory(treatment)
