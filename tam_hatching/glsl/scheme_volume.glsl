/* Webb 2002 Sec 3.1: one 3D texture per level, tone on the third axis.  Slice 0 of every level is blank
 * paper (darkness 0), slice k > 0 is TAM slice k - 1.  The tone LUT maps darkness to the r coordinate
 * through the level's slice tones, so r hits slice centres exactly at their tones: that is the paper's
 * border-interpolation correction (pure paper at darkness 0, the darkest slice at darkness 1). */

float volume_r(int l, float d)
{
  return textureLod(tone_lut, vec2((d * float(LUT_SIZE - 1) + 0.5) / float(LUT_SIZE),
                                   (float(l) + 0.5) / float(N_LEVELS)), 0.0).r;
}

vec3 scheme_level(int l, vec2 t)
{
  vec3 c = fetch_level(l, vec3(tile_coord(l, t), volume_r(l, g_dark))).rgb;
  return obj.options.w > 0.5 ? c : c.rrr;
}

/* The finest level magnified, its strokes cut to `s` (lib_edge.glsl; grey TAMs only). */
vec3 scheme_close(vec2 t, float s)
{
  float ink = 0.0;
  for (int k = 0; k < edge_taps(s); k++) {
    float r = volume_r(0, edge_tone(g_dark, s));
    ink += 0.25 * (1.0 - fetch_level(0, vec3(tile_coord(0, edge_tap(t, s, k)), r)).r);
  }
  return vec3(1.0 - edge_cut(ink, s));
}
