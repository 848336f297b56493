/* Praun et al. 2001: six tone images (two RGB layers of the levels' atlas, 255 = paper) blended with
 * per-vertex weights (v_w0 = white, t0, t1, t2; v_w1 = t3, t4, t5), interpolated across each triangle. */

vec3 scheme_level(int l, vec2 t)
{
  vec2 p = tile_coord(l, t);
  vec3 a = fetch_tam(p, 0.0).rgb;
  vec3 b = fetch_tam(p, 1.0).rgb;
  float v = v_w0.x + dot(v_w0.yzw, a) + dot(v_w1.xyz, b);
  return vec3(v);
}
