avt_add_module(kinematics
  SOURCES src/chain.cpp src/urdf_loader.cpp src/urdf_visuals.cpp src/rpy.cpp src/ik.cpp
  PUBLIC_DEPS avt::base Eigen3::Eigen
  PRIVATE_DEPS avt::third_party::urdfdom)
# Chain::Evaluate runs every control period: -O3 as the controller (core/control/CMakeLists.txt)
if(AVT_OPTIMIZE_HOT_PATHS)
  set_source_files_properties(src/chain.cpp PROPERTIES COMPILE_OPTIONS "-O3")
endif()
