avt_add_test(test_xr SOURCES test_view.cpp DEPS avt::xr)

# Through the real loader and an OpenXR runtime (Monado's null compositor: ../shared/openxr, or
# whatever XR_RUNTIME_JSON names), on the GLX binding under a virtual X server, with the Khronos
# core validation layer: exits 77 (CTest: skipped) saying why when there is no runtime.
add_executable(test_xr_runtime test_xr_runtime.cpp)
target_link_libraries(test_xr_runtime PRIVATE avt_test_support avt::app avt::xr)
avt_set_warnings(test_xr_runtime)
add_dependencies(test_xr_runtime avteleop)
target_compile_definitions(test_xr_runtime PRIVATE AVT_EXECUTABLE="$<TARGET_FILE:avteleop>")
add_test(NAME test_xr_runtime COMMAND xvfb-run -a -s "-screen 0 1024x768x24" $<TARGET_FILE:test_xr_runtime>)
set_tests_properties(test_xr_runtime PROPERTIES SKIP_RETURN_CODE 77)
