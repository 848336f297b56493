/* Crisp strokes where texels are drawn larger than pixels.  Where a level is magnified, the GPU's
 * bilinear blend of a thin stroke's texels is a grey ramp as wide as a texel, beaded where the stroke
 * crosses texel corners.  The volume and threshold schemes then average four taps EDGE_TAP texels apart
 * (they even out the beads) and cut the blend to solid ink from EDGE_INK, with a ramp of about a pixel,
 * looked up at a darkness that keeps the tone's share of ink (pack.edge_tones, pack.volume_edge_tones:
 * rising with darkness, so ink still only grows with it, pixel by pixel). */

/* Across a stroke's edge the four-tap blend rises about 0.4 to 0.5 ink per texel (the default hatch TAM,
 * tones 0.2-0.5): this factor times the pixels per texel makes its ramp about a pixel, as wide as a
 * box-filtered edge's. */
#define EDGE_SHARPNESS 2.5

/* Screen pixels per texel of level l at this pixel (> 1: magnified). */
float level_mag(int l)
{
  return exp2(level_lod(l) - g_rho);
}

/* How much of the cut level l takes: none up to 1.4 pixels per texel (strokes under two pixels wide, where
 * the TAM's own anti-aliasing is right and the plain lookup cheaper), all from two; the taps' spread and
 * the lookup tone go with it, so near 0 the lookup is the plain one.  Any level: the finest close up, the
 * coarser ones where a level bias (or the stroke size, pipeline.stroke_size_factor) draws them larger than
 * their texels.  None for colour TAMs: how much ink a texel has is not in its colour (a solid light ink
 * reads as little ink and would be cut). */
float edge_strength(int l)
{
  return obj.options.w > 0.5 ? 0.0 : clamp(2.0 * (level_lod(l) - g_rho) - 1.0, 0.0, 1.0);
}

/* The darkness to look level l up at, for darkness d: its row of obj.edge_tones, linear between its
 * samples, mixed in by the cut's strength s.  From the uniform buffer, not a texture: a fetch costs every
 * pixel, cut or not. */
float edge_tone(float d, float s, int l)
{
  float x = clamp(d, 0.0, 1.0) * float(EDGE_SAMPLES - 1);
  int i = min(int(x), EDGE_SAMPLES - 2) + l * EDGE_SAMPLES;
  float a = obj.edge_tones[i / 4][i % 4];
  float b = obj.edge_tones[(i + 1) / 4][(i + 1) % 4];
  return mix(d, mix(a, b, x - float(i - l * EDGE_SAMPLES)), s);
}

/* How many taps: four where the level is cut, else one, the plain lookup.  A loop of this count, not an
 * if: on a SIMD rasterizer (llvmpipe) both sides of an if run, and a loop runs as often as the pixels
 * drawn together need (at least once: so its one pass is the plain lookup). */
int edge_taps(float s)
{
  return s > 0.0 ? 4 : 1;
}

/* Tap k of edge_taps(s) on level l, in tile coordinates, diagonally around t (t itself at s = 0). */
vec2 edge_tap(vec2 t, float s, int k, int l)
{
  vec2 o = vec2(EDGE_TAP * s / level_size(l));
  return t + o * vec2(k < 2 ? 1.0 : -1.0, (k == 0 || k == 3) ? 1.0 : -1.0);
}

float edge_cut(float ink, float s, int l)
{
  return mix(ink, clamp((ink - EDGE_INK) * (EDGE_SHARPNESS * level_mag(l)) + 0.5, 0.0, 1.0), s);
}
