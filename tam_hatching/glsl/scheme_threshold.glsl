/* Webb 2002 Sec 3.2: per texel, a piecewise constant transfer function with up to 7 transitions.
 * Layer 0 = x0..x3, layer 1 = (x4, x5, x6, obj.modulation mask), layer 2 = h0..h3, layer 3 = (h4, h5, h6,
 * splotch mask).  Ink at darkness d = sum_i h_i * step(x_i, d).  The thresholds are interpolated
 * (bilinearly) before the comparison, which is what keeps strokes crisp. */

vec4 fetch_layer(int l, vec2 p, float layer)
{
  vec3 q = vec3(p, layer);
#if N_LEVELS > 0
  if (l == 0) return textureLod(tam0, q, 0.0);
#endif
#if N_LEVELS > 1
  if (l == 1) return textureLod(tam1, q, 0.0);
#endif
#if N_LEVELS > 2
  if (l == 2) return textureLod(tam2, q, 0.0);
#endif
#if N_LEVELS > 3
  if (l == 3) return textureLod(tam3, q, 0.0);
#endif
#if N_LEVELS > 4
  if (l == 4) return textureLod(tam4, q, 0.0);
#endif
#if N_LEVELS > 5
  if (l == 5) return textureLod(tam5, q, 0.0);
#endif
  return vec4(1.0);
}

vec3 scheme_level(int l, vec2 t)
{
  float s = l < 4 ? obj.level_size_a[l] : obj.level_size_b[l - 4];
  vec2 p = (t * s + 1.0) / (s + 2.0);
  vec4 x0 = fetch_layer(l, p, 0.0);
  vec4 x1 = fetch_layer(l, p, 1.0);
  vec4 h0 = fetch_layer(l, p, 2.0);
  vec4 h1 = fetch_layer(l, p, 3.0);
  float d = g_dark;
  float ink = dot(h0, step(x0, vec4(d))) + dot(h1.xyz, step(x1.xyz, vec3(d)));
  return vec3(1.0 - clamp(ink, 0.0, 1.0));
}
