// The colormap of the cloud and its legend (the same five stops as avt::render::Colormap):
// dark blue, cyan, green, yellow, red, linear between them.
vec3 avt_colormap(float t) {
  const vec3 c0 = vec3(0.10, 0.15, 0.65);
  const vec3 c1 = vec3(0.00, 0.75, 0.90);
  const vec3 c2 = vec3(0.20, 0.80, 0.25);
  const vec3 c3 = vec3(0.98, 0.85, 0.10);
  const vec3 c4 = vec3(0.85, 0.10, 0.10);
  float s = clamp(t, 0.0, 1.0) * 4.0;
  if (s < 1.0) return mix(c0, c1, s);
  if (s < 2.0) return mix(c1, c2, s - 1.0);
  if (s < 3.0) return mix(c2, c3, s - 2.0);
  return mix(c3, c4, s - 3.0);
}
