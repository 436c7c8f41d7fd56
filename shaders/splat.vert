#version 330 core
// The full-screen triangle of the splatted cloud's resolve pass (no vertex buffer: gl_VertexID).
void main() {
  vec2 p = vec2(gl_VertexID == 1 ? 3.0 : -1.0, gl_VertexID == 2 ? 3.0 : -1.0);
  gl_Position = vec4(p, 0.0, 1.0);
}
