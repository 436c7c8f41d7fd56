#version 330 core
// The cloud splatted on the CPU (avt::render::CloudSplat): one packed word per pixel, the window
// depth in the high 24 bits and the colormap index in the low 8. The depth goes out as
// gl_FragDepth, so the depth test against the meshes drawn before hides what they hide.
uniform usampler2D u_splat;
out vec4 frag_color;
// avt_colormap() is prepended from colormap.glsl
void main() {
  uint word = texelFetch(u_splat, ivec2(gl_FragCoord.xy), 0).r;
  if (word == 0xFFFFFFFFu) discard;
  gl_FragDepth = float(word >> 8u) / 16777215.0;
  frag_color = vec4(avt_colormap(float(word & 255u) / 255.0), 1.0);
}
