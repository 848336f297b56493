/* Webb 2002 Sec 3.1: a 3D texture of the levels (an atlas), tone on the third axis.  Slice 0 of every
 * level is blank paper (darkness 0), slice k > 0 is TAM slice k - 1.  The tone LUT maps darkness to the r
 * coordinate through the level's slice tones, so r hits slice centres exactly at their tones: that is the
 * paper's border-interpolation correction (pure paper at darkness 0, the darkest slice at darkness 1). */

float volume_r(int l, float d)
{
  return textureLod(tone_lut, vec2((d * float(LUT_SIZE - 1) + 0.5) / float(LUT_SIZE),
                                   (float(l) + 0.5) / float(N_LEVELS)), 0.0).r;
}

vec3 scheme_level(int l, vec2 t)
{
  vec3 c = fetch_tam(tile_coord(l, t), volume_r(l, g_dark)).rgb;
  return obj.options.w > 0.5 ? c : c.rrr;
}

/* Level l at t, its strokes cut to s close up (lib_edge.glsl; never for colour TAMs); s = 0: the plain
 * lookup. */
vec3 scheme_cut(int l, vec2 t, float s)
{
  int n = edge_taps(s);
  float r = volume_r(l, edge_tone(g_dark, s, l));
  vec3 c = vec3(0.0);
  for (int k = 0; k < n; k++) {
    c += fetch_tam(tile_coord(l, edge_tap(t, s, k, l)), r).rgb;
  }
  c /= float(n);
  return obj.options.w > 0.5 ? c : vec3(1.0 - edge_cut(1.0 - c.r, s, l));
}
