#version 330 core
// Depth cameras: the scene seen from a camera's optical frame (x right, y down, z forward).
layout(location = 0) in vec3 a_position;
uniform mat4 u_model;            // mesh frame -> B
uniform mat4 u_camera_from_B;    // B -> the camera's optical frame
uniform mat4 u_projection;       // the pinhole's intrinsics as a GL projection
out float v_depth;               // m along the optical axis
void main() {
  vec4 p_c = u_camera_from_B * u_model * vec4(a_position, 1.0);
  v_depth = p_c.z;
  // optical (z forward, y down) to GL eye space (z backward, y up)
  gl_Position = u_projection * vec4(p_c.x, -p_c.y, -p_c.z, 1.0);
}
