/* Webb 2002 Sec 3.1: one 3D texture per level, tone on the third axis.  Slice 0 of every level is blank
 * paper (darkness 0), slice k > 0 is TAM slice k - 1.  The tone LUT maps darkness to the r coordinate
 * through the level's slice tones, so r hits slice centres exactly at their tones: that is the paper's
 * border-interpolation correction (pure paper at darkness 0, the darkest slice at darkness 1). */

vec3 sample_volume(int l, vec3 p)
{
#if N_LEVELS > 0
  if (l == 0) return textureLod(tam0, p, 0.0).rgb;
#endif
#if N_LEVELS > 1
  if (l == 1) return textureLod(tam1, p, 0.0).rgb;
#endif
#if N_LEVELS > 2
  if (l == 2) return textureLod(tam2, p, 0.0).rgb;
#endif
#if N_LEVELS > 3
  if (l == 3) return textureLod(tam3, p, 0.0).rgb;
#endif
#if N_LEVELS > 4
  if (l == 4) return textureLod(tam4, p, 0.0).rgb;
#endif
#if N_LEVELS > 5
  if (l == 5) return textureLod(tam5, p, 0.0).rgb;
#endif
  return vec3(1.0);
}

vec3 scheme_level(int l, vec2 t)
{
  float s = l < 4 ? obj.level_size_a[l] : obj.level_size_b[l - 4];
  /* Tiles carry a one-texel wrapped border, so clamp-to-edge filtering still wraps. */
  vec2 p = (t * s + 1.0) / (s + 2.0);
  float r = textureLod(tone_lut, vec2((g_dark * float(LUT_SIZE - 1) + 0.5) / float(LUT_SIZE),
                                      (float(l) + 0.5) / float(N_LEVELS)), 0.0).r;
  vec3 c = sample_volume(l, vec3(p, r));
  return obj.options.w > 0.5 ? c : c.rrr;
}
