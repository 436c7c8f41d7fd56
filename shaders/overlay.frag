#version 330 core
in float v_value;
uniform vec4 u_text_color;
out vec4 frag_color;
// avt_colormap() is prepended from colormap.glsl
void main() { frag_color = v_value < 0.0 ? u_text_color : vec4(avt_colormap(v_value), 1.0); }
