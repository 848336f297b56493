/* Praun et al. 2001: six tone images (two RGB textures per level, 255 = paper) blended with per-vertex
 * weights (v_w0 = white, t0, t1, t2; v_w1 = t3, t4, t5), interpolated across each triangle. */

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
  vec3 a = fetch_layer(l, p, 0.0).rgb;
  vec3 b = fetch_layer(l, p, 1.0).rgb;
  float v = v_w0.x + dot(v_w0.yzw, a) + dot(v_w1.xyz, b);
  return vec3(v);
}
