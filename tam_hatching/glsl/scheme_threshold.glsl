/* Webb 2002 Sec 3.2: per texel, a piecewise constant transfer function with up to 7 transitions.
 * Layer 0 = x0..x3, layer 1 = (x4, x5, x6, obj.modulation mask), layer 2 = h0..h3, layer 3 = (h4, h5, h6,
 * splotch mask).  Ink at darkness d = sum_i h_i * step(x_i, d).  The thresholds are interpolated
 * (bilinearly) before the comparison, which is what keeps strokes crisp. */

float ink_at(int l, vec2 t, float d)
{
  vec2 p = tile_coord(l, t);
  vec4 x0 = fetch_tam(p, 0.0);
  vec4 x1 = fetch_tam(p, 1.0);
  vec4 h0 = fetch_tam(p, 2.0);
  vec4 h1 = fetch_tam(p, 3.0);
  return clamp(dot(h0, step(x0, vec4(d))) + dot(h1.xyz, step(x1.xyz, vec3(d))), 0.0, 1.0);
}

vec3 scheme_level(int l, vec2 t)
{
  return vec3(1.0 - ink_at(l, t, g_dark));
}

/* Level l at t, its strokes cut to s close up (lib_edge.glsl); s = 0: the plain lookup. */
vec3 scheme_cut(int l, vec2 t, float s)
{
  int n = edge_taps(s);
  float d = edge_tone(g_dark, s, l);
  float ink = 0.0;
  for (int k = 0; k < n; k++) {
    ink += ink_at(l, edge_tap(t, s, k, l), d);
  }
  return vec3(1.0 - edge_cut(ink / float(n), s, l));
}
