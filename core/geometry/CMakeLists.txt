avt_add_module(geometry
  SOURCES src/mesh.cpp src/primitives.cpp src/door_panel.cpp src/mesh_io.cpp src/mesh_distance.cpp
  PUBLIC_DEPS avt::base avt::abi Eigen3::Eigen
  PRIVATE_DEPS assimp::assimp)
