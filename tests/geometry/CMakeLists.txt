avt_add_test(test_geometry SOURCES test_door_panel.cpp test_mesh_io.cpp DEPS avt::geometry)
