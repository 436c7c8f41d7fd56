#version 330 core
// Lambert with a headlight-like key light and ambient; `u_unlit` draws the exact colour (the state
// indicator, marks), so that probe pixels read back the documented RGB.
in vec3 v_normal_B;
in vec3 v_position_B;
in vec3 v_color;
uniform vec4 u_color;
uniform bool u_vertex_color;  // the vertex's colour instead of u_color
uniform bool u_unlit;
uniform vec3 u_light_dir_B;   // towards the light, unit
out vec4 frag_color;
void main() {
  vec4 color = u_vertex_color ? vec4(v_color, 1.0) : u_color;
  if (u_unlit) {
    frag_color = color;
    return;
  }
  vec3 n = normalize(v_normal_B);
  float lambert = abs(dot(n, u_light_dir_B));  // two-sided: open meshes (the door) light from both sides
  frag_color = vec4(color.rgb * (0.35 + 0.65 * lambert), color.a);
}
