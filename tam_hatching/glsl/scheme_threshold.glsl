/* Webb 2002 Sec 3.2: per texel, a piecewise constant transfer function with up to 7 transitions.
 * Layer 0 = x0..x3, layer 1 = (x4, x5, x6, obj.modulation mask), layer 2 = h0..h3, layer 3 = (h4, h5, h6,
 * splotch mask).  Ink at darkness d = sum_i h_i * step(x_i, d).  The thresholds are interpolated
 * (bilinearly) before the comparison, which is what keeps strokes crisp. */

/* Across a stroke's edge the four-tap blend rises about 0.4 to 0.5 ink per texel (the default hatch TAM,
 * tones 0.2-0.5): this factor times the pixels per texel makes its ramp about a pixel, as wide as a
 * box-filtered edge's. */
#define EDGE_SHARPNESS 2.5
/* In the darkest tones the paper left is specks between overlapping strokes, mostly grey blend: cut to
 * ink or paper they turn blotchy, so crisp edges fade out over these darknesses. */
#define EDGE_DARK_FROM 0.75
#define EDGE_DARK_TO 0.9

float ink_at(int l, vec2 t, float d)
{
  vec2 p = tile_coord(l, t);
  vec4 x0 = fetch_level(l, vec3(p, 0.0));
  vec4 x1 = fetch_level(l, vec3(p, 1.0));
  vec4 h0 = fetch_level(l, vec3(p, 2.0));
  vec4 h1 = fetch_level(l, vec3(p, 3.0));
  return clamp(dot(h0, step(x0, vec4(d))) + dot(h1.xyz, step(x1.xyz, vec3(d))), 0.0, 1.0);
}

vec3 scheme_level(int l, vec2 t)
{
  float d = g_dark;
  if (l > 0 || g_mag <= 1.0 || d >= EDGE_DARK_TO) {
    return vec3(1.0 - ink_at(l, t, d));
  }
  /* Magnified, the bilinear blend of a thin stroke's texels is a grey ramp as wide as a texel, beaded
   * where the stroke crosses texel corners.  Four taps EDGE_TAP texels apart even out the beads; ink is
   * drawn solid past the edge level (pack.edge_ink: where those taps keep the tone's share of ink) with
   * a ramp of about a pixel.  Both fade in from one texel per pixel (the plain lookup) to two. */
  float s = clamp(log2(g_mag), 0.0, 1.0) * (1.0 - smoothstep(EDGE_DARK_FROM, EDGE_DARK_TO, d));
  vec2 o = vec2(EDGE_TAP * s / obj.level_size_a.x);
  float ink = 0.25 * (ink_at(0, t + o, d) + ink_at(0, t - o, d) + ink_at(0, t + vec2(o.x, -o.y), d) +
                      ink_at(0, t + vec2(-o.x, o.y), d));
  float e = textureLod(edge_ink, vec2((d * float(EDGE_SAMPLES - 1) + 0.5) / float(EDGE_SAMPLES), 0.5), 0.0).r;
  float crisp = clamp((ink - e) * (EDGE_SHARPNESS * g_mag) + 0.5, 0.0, 1.0);
  return vec3(1.0 - mix(ink, crisp, s));
}
