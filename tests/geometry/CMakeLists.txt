avt_add_test(test_geometry SOURCES test_door_panel.cpp test_mesh_io.cpp test_mesh_distance.cpp DEPS avt::geometry)
