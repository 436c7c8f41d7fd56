#version 330 core
// Meshes (robot links, workpiece, table, markers): positions and normals in the mesh frame.
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_color;  // per vertex (the treatment map); else u_color
uniform mat4 u_model;         // mesh frame -> B
uniform mat4 u_view_projection;
out vec3 v_normal_B;
out vec3 v_position_B;
out vec3 v_color;
void main() {
  v_color = a_color;
  vec4 p = u_model * vec4(a_position, 1.0);
  v_position_B = p.xyz;
  v_normal_B = mat3(u_model) * a_normal;
  gl_Position = u_view_projection * p;
}
