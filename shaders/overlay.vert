#version 330 core
// 2-D overlays (the legend's bar and labels) in pixels from the bottom-left corner.
layout(location = 0) in vec2 a_pixel;
layout(location = 1) in float a_value;  // the colormap value at this vertex (bar), or < 0 (text)
uniform vec2 u_viewport;
out float v_value;
void main() {
  v_value = a_value;
  gl_Position = vec4(2.0 * a_pixel / u_viewport - 1.0, 0.0, 1.0);
}
