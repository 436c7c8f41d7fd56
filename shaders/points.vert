#version 330 core
// The depth cameras' cloud, coloured by a colormap instead of its RGB (the paper's footnote 1):
// by depth (distance from the viewer), by height (z in B), or by the distance to the modelled
// surfaces (a per-point attribute computed on the CPU).
layout(location = 0) in vec3 a_position;   // m, B
layout(location = 1) in float a_distance;  // m to the modelled surfaces
uniform mat4 u_view_projection;
uniform vec3 u_eye_B;
uniform int u_mode;          // 0 depth, 1 height, 2 distance to the model
uniform vec2 u_range;        // the colormap's [min, max] in m
uniform float u_point_size;  // px
out float v_value;
void main() {
  float value = u_mode == 0 ? distance(a_position, u_eye_B) : (u_mode == 1 ? a_position.z : a_distance);
  v_value = clamp((value - u_range.x) / max(u_range.y - u_range.x, 1e-9), 0.0, 1.0);
  gl_Position = u_view_projection * vec4(a_position, 1.0);
  gl_PointSize = u_point_size;
}
