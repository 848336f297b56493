/* Crisp strokes close up.  Where the finest level is magnified (texels larger than pixels), the GPU's
 * bilinear blend of a thin stroke's texels is a grey ramp as wide as a texel, beaded where the stroke
 * crosses texel corners.  The volume and threshold schemes then average four taps EDGE_TAP texels apart
 * (they even out the beads) and cut the blend to solid ink from EDGE_INK, with a ramp of about a pixel,
 * looked up at a darkness that keeps the tone's share of ink (pack.edge_tones, pack.volume_edge_tones:
 * rising with darkness, so ink still only grows with it, pixel by pixel). */

/* Across a stroke's edge the four-tap blend rises about 0.4 to 0.5 ink per texel (the default hatch TAM,
 * tones 0.2-0.5): this factor times the pixels per texel makes its ramp about a pixel, as wide as a
 * box-filtered edge's. */
#define EDGE_SHARPNESS 2.5

/* How much of the cut the finest level takes: none up to 1.4 pixels per texel (strokes under two pixels
 * wide, where the TAM's own anti-aliasing is right and the plain lookup cheaper), all from two; the taps'
 * spread and the lookup tone go with it, so near 0 the lookup is the plain one.  None for colour TAMs: how
 * much ink a texel has is not in its colour (a solid light ink reads as little ink and would be cut).
 * Above 0 only where the finest level is drawn alone. */
float edge_strength()
{
  return obj.options.w > 0.5 ? 0.0 : clamp(2.0 * log2(g_mag) - 1.0, 0.0, 1.0);
}

/* The darkness to look the finest level up at, for darkness d: obj.edge_tones, linear between its
 * samples, mixed in by the cut's strength s.  From the uniform buffer, not a texture: a fetch costs every
 * pixel, cut or not. */
float edge_tone(float d, float s)
{
  float x = clamp(d, 0.0, 1.0) * float(EDGE_SAMPLES - 1);
  int i = min(int(x), EDGE_SAMPLES - 2);
  float a = obj.edge_tones[i / 4][i % 4];
  float b = obj.edge_tones[(i + 1) / 4][(i + 1) % 4];
  return mix(d, mix(a, b, x - float(i)), s);
}

/* How many taps: four where the level is cut, else one, the plain lookup.  A loop of this count, not an
 * if: on a SIMD rasterizer (llvmpipe) both sides of an if run, and a loop runs as often as the pixels
 * drawn together need (at least once: so its one pass is the plain lookup). */
int edge_taps(float s)
{
  return s > 0.0 ? 4 : 1;
}

/* Tap k of edge_taps(s), in tile coordinates, diagonally around t (t itself at s = 0). */
vec2 edge_tap(vec2 t, float s, int k)
{
  vec2 o = vec2(EDGE_TAP * s / obj.level_size_a.x);
  return t + o * vec2(k < 2 ? 1.0 : -1.0, (k == 0 || k == 3) ? 1.0 : -1.0);
}

float edge_cut(float ink, float s)
{
  return mix(ink, clamp((ink - EDGE_INK) * (EDGE_SHARPNESS * g_mag) + 0.5, 0.0, 1.0), s);
}
