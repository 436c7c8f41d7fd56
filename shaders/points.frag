#version 330 core
in float v_value;
out vec4 frag_color;
// avt_colormap() is prepended from colormap.glsl
void main() { frag_color = vec4(avt_colormap(v_value), 1.0); }
