/* Webb 2002 Sec 3.1: one 3D texture per level, tone on the third axis.  Slice 0 of every level is blank
 * paper (darkness 0), slice k > 0 is TAM slice k - 1.  The tone LUT maps darkness to the r coordinate
 * through the level's slice tones, so r hits slice centres exactly at their tones: that is the paper's
 * border-interpolation correction (pure paper at darkness 0, the darkest slice at darkness 1). */

vec3 scheme_level(int l, vec2 t)
{
  vec2 p = tile_coord(l, t);
  float r = textureLod(tone_lut, vec2((g_dark * float(LUT_SIZE - 1) + 0.5) / float(LUT_SIZE),
                                      (float(l) + 0.5) / float(N_LEVELS)), 0.0).r;
  vec3 c = fetch_level(l, vec3(p, r)).rgb;
  return obj.options.w > 0.5 ? c : c.rrr;
}
