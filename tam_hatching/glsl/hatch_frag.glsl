/* Shared fragment stage: tone, parameterization (UV map or box projection), level of detail, output.
 * The scheme file included before this one defines `vec3 scheme_level(int level, vec2 tile_uv)`, returning
 * reflectance relative to white paper (1 = paper), reading the globals g_dark / v_w0 / v_w1. */

/* Level of detail -> the two levels to blend (clamped at both ends), and the blend weight of the
 * coarser one. */
int level_of(float lod, out float f)
{
  f = 0.0;
  if (lod <= 0.0) {
    return 0;
  }
  for (int l = 0; l < N_LEVELS - 1; l++) {
    float a = level_lod(l), b = level_lod(l + 1);
    if (lod < b) {
      /* Blend over the middle half of the interval only: both levels have the pixel's tone, so the blend
       * keeps tone at any weight, but every blended pixel greys the strokes one level has and the other
       * not. */
      f = clamp(2.0 * (lod - a) / (b - a) - 0.5, 0.0, 1.0);
      return l;
    }
  }
  return N_LEVELS - 1;
}

/* Repetition: stroke space is cut into patches about TILE_PATCH tiles across (the cells of a slightly
 * jittered triangular lattice, with wavy borders), each reading the TAM at its own random offset, turned
 * by up to TILE_TURN radians either way, plus 0 or 180 degrees (which keeps stroke directions): within a
 * patch strokes stay whole, and patch to patch their angle varies a little, as in hand hatching.
 *
 * Borders: a hard cut ends every stroke crossing it on one line (a seam, with stubs of cut strokes).
 * Instead, within TILE_BAND of a border each patch near enough takes a share e_k of the tone in
 * log-reflectance, 1 - d_k = (1 - d)^e_k with the shares summing to 1, and their strokes are laid over
 * each other (reflectances multiply).  The TAM drops whole strokes as its tone falls, so across the band
 * one patch's strokes thin out stroke by stroke while the other's come in: strokes end at staggered
 * places, none are greyed, and the mean tone is kept (independent patterns: the product of the means). */
#define TILE_PATCH 2.0
#define TILE_TURN 0.14
#define TILE_BAND 0.2 /* half-width of the band, in tiles */
vec2 hash22(vec2 p)
{
  vec3 p3 = fract(vec3(p.xyx) * vec3(0.1031, 0.1030, 0.0973));
  p3 += dot(p3, p3.yzx + 33.33);
  return fract((p3.xx + p3.yz) * p3.zy);
}

vec4 cell_variant(vec2 id)
{
  vec2 h = hash22(id * 1.618 + v_tile.z + 7.0);
  vec2 r = hash22(id.yx + 3.0);
  float a = (2.0 * r.x - 1.0) * TILE_TURN + (r.y < 0.5 ? 3.14159265 : 0.0);
  return vec4(v_tile.xy + h, cos(a), sin(a));
}

/* The patches at st: the lattice sites of the (up to) three nearest, their tone shares in e (summing to
 * 1); returns how many have a share.  The sites: a triangular lattice (one site per unit area), each
 * jittered by up to TILE_JITTER per axis.  Weights are non-zero only within about 0.1 of a site's
 * cell, and a cell of the unjittered lattice lies more than 0.3 from every triangle without its site, so
 * the three corners of the lattice triangle holding p are the only candidates: no search, and exact as
 * long as the jitter stays small (checked on 200k points against a search of 25 sites: exact at 0.1,
 * not at 0.15).  Scalars, not arrays: a local array indexed per pixel goes through memory on a SIMD
 * rasterizer. */
#define TILE_JITTER 0.1
#define TRI_SIDE 1.0745699 /* sqrt(2 / sqrt(3)): one site per unit area */
#define TRI_ROW 0.9306049  /* TRI_SIDE * sqrt(3) / 2 */
vec2 tri_site(vec2 g)
{
  return vec2(TRI_SIDE * (g.x + 0.5 * g.y), TRI_ROW * g.y) +
         TILE_JITTER * (2.0 * hash22(g + v_tile.z) - 1.0);
}

int tile_cells(vec2 st, out vec2 c0, out vec2 c1, out vec2 c2, out vec3 e)
{
  e = vec3(1.0, 0.0, 0.0);
  c0 = c1 = c2 = vec2(0.0);
  if (obj.tile_vary.x < 0.5) {
    return 0; /* no patches: the object's offset alone */
  }
  vec2 p = st / TILE_PATCH;
  p += 0.25 * sin(p.yx * vec2(2.7, 2.3) + v_tile.z);
  /* Lattice coordinates; the triangle (g, g + x, g + y) or (g + 1, g + x, g + y). */
  float v = p.y / TRI_ROW;
  vec2 l = vec2(p.x / TRI_SIDE - 0.5 * v, v);
  vec2 g = floor(l);
  vec2 f = l - g;
  c0 = g + (f.x + f.y > 1.0 ? vec2(1.0) : vec2(0.0));
  c1 = g + vec2(1.0, 0.0);
  c2 = g + vec2(0.0, 1.0);
  vec3 d = vec3(dot(p - tri_site(c0), p - tri_site(c0)),
                dot(p - tri_site(c1), p - tri_site(c1)),
                dot(p - tri_site(c2), p - tri_site(c2)));
  /* Nearest first (a sorting network of three). */
  vec2 t;
  float s;
  if (d.y < d.x) {
    s = d.x; d.x = d.y; d.y = s;
    t = c0; c0 = c1; c1 = t;
  }
  if (d.z < d.y) {
    s = d.y; d.y = d.z; d.z = s;
    t = c1; c1 = c2; c2 = t;
  }
  if (d.y < d.x) {
    s = d.x; d.x = d.y; d.y = s;
    t = c0; c0 = c1; c1 = t;
  }
  /* |p - q_k|^2 - |p - q_nearest|^2 is about 2 x the distance to their border (site spacing about 1):
   * weights fall from 1 on the border to 0 at TILE_BAND from it, continuous across every border. */
  vec3 w = max(vec3(1.0) - (d - d.x) / (2.0 * TILE_BAND / TILE_PATCH), vec3(0.0));
  e = w / (w.x + w.y + w.z);
  return w.z > 0.0 ? 3 : (w.y > 0.0 ? 2 : 1);
}

vec3 levels_at(int l0, float f, vec2 st, vec4 v)
{
  vec2 t = fract(vec2(v.z * st.x - v.w * st.y, v.w * st.x + v.z * st.y) + v.xy);
#ifdef EDGE_TAP
  /* Where a level is magnified, its strokes are cut (lib_edge.glsl). */
  vec3 c = scheme_cut(l0, t, edge_strength(l0));
  if (f > 0.0) {
    c = mix(c, scheme_cut(l0 + 1, t, edge_strength(l0 + 1)), f);
  }
#else
  vec3 c = scheme_level(l0, t);
  if (f > 0.0) {
    c = mix(c, scheme_level(l0 + 1, t), f);
  }
#endif
  return c;
}

/* One octave of the TAM at st (already scaled): anisotropic level of detail, where the pixel's footprint
 * is long and thin (a surface seen at a grazing angle), up to MAX_ANISO samples spread along its long axis,
 * each at the level of detail of the short axis (or of the long one / MAX_ANISO where it is longer still),
 * instead of one blurred sample at the level of the long axis.  ``lod``: the level of detail of this
 * octave, ``rho``: log2 of its texels per pixel (without the bias), ``n``: the samples, ``axis``: the long
 * axis, ``pin``: the one level to read (-1: the level of detail picks and blends two).  The tone of this
 * octave is g_dark. */
#define MAX_ANISO 4
vec3 hatch_octave(vec2 st, vec2 axis, int n, float lod, float rho, int pin)
{
  float f = 0.0;
  g_rho = rho;
  int l0 = pin >= 0 ? pin : level_of(lod, f);
  vec2 c0, c1, c2;
  vec3 e;
  int m = tile_cells(st, c0, c1, c2, e);
#ifdef SCHEME_BLEND6
  /* Six-tone weights come from the vertex tone, not g_dark, so the tone cannot be shared: a linear blend
   * would show the bands as grey strokes.  The nearest patch alone (hard borders). */
  m = min(m, 1);
#endif
  float dark = g_dark;
  /* Loops of n and m, not guarded steps up to MAX_ANISO / 3: on a SIMD rasterizer (llvmpipe) masked-off
   * code still runs, a loop runs only as often as the pixels drawn together need. */
  vec3 c = vec3(0.0);
  for (int k = 0; k < max(m, 1); k++) {
    vec4 v = m == 0 ? vec4(v_tile.xy, 1.0, 0.0) : cell_variant(k == 0 ? c0 : (k == 1 ? c1 : c2));
    float share = k == 0 ? e.x : (k == 1 ? e.y : e.z);
    vec3 b = vec3(0.0);
    g_dark = m > 1 ? 1.0 - pow(max(1.0 - dark, 0.0), share) : dark;
    for (int i = 0; i < n; i++) {
      b += levels_at(l0, f, st + axis * ((float(i) + 0.5) / float(n) - 0.5), v);
    }
    b /= float(n);
    c = k == 0 ? b : c * b;
  }
  g_dark = dark;
  return c;
}

/* Infinite zoom: the TAM's levels span a footprint range of 2^(N_LEVELS - 1); beyond it (a surface close to
 * the camera, a UV square stretched over a large floor, a far or densely unwrapped surface) the finest level
 * would be magnified or the coarsest minified, and strokes would balloon or grey.  There the TAM is read at
 * st x 2^k, the octave k that brings the footprint back into the range, so strokes keep their width on
 * screen at any distance.  Two neighbouring octaves are blended as overlapping patches are (tile_cells): each
 * takes a share of the tone in log-reflectance, 1 - d_k = (1 - d)^share_k, and their reflectances multiply.
 * The TAM nests in tone (a lighter tone is a subset of a darker one's strokes), so as one octave's share
 * falls its strokes drop out one by one while the other's come in: no stroke is greyed, the threshold
 * scheme stays binary, and the mean tone is kept (independent patterns: the product of the means).  Each
 * octave reads the TAM at its own offset, so two octaves do not show the same strokes at two sizes.  Inside
 * the range k = 0: the levels alone, as before.  Beyond it each octave reads one level, the finest (close)
 * or the coarsest (far): a blend of two levels greys the strokes one has and the other not, and the octave
 * blend takes its place there. */
#define OCTAVE_MAX 24.0
#define OCTAVE_WRAP 256.0 /* tiles (octave_st) */

/* The blend weight of the second octave over an octave's step x in [0, 1): over the whole step (not its
 * middle half, as the levels blend in level_of), since the octaves share no strokes and a steeper ramp
 * swaps them faster as the camera moves (1 % closer changed a 16 px block's darkness by up to 0.048 over
 * the middle half, 0.038 over the whole step, 0.012 in a level blend). */
float octave_ramp(float x)
{
  return clamp(x, 0.0, 1.0);
}

/* Octave k's place in stroke space: st itself at k = 0 (the levels' own octave, as inside the range);
 * else st wrapped before scaling (an octave 2^k finer would otherwise lose its texels to float precision)
 * and offset, so two octaves do not show the same strokes at two sizes.  The wrap is centred on
 * 0, where a box projection's object coordinates cross it: the patches (tile_cells) are not periodic, so
 * a wrap shows as a seam, here only 128 tiles from the origin. */
vec2 octave_st(vec2 st, float k)
{
  if (k == 0.0) {
    return st;
  }
  vec2 sw = st - OCTAVE_WRAP * floor(st / OCTAVE_WRAP + 0.5);
  /* The offset is a plain function of k (no hash, no seed) so the EEVEE node group reads the same. */
  return sw * exp2(k) + 16.0 * fract(k * vec2(0.7548777, 0.5698403));
}

vec3 hatch_at(vec2 st, vec2 dx, vec2 dy)
{
  if (any(isnan(vec4(st, dx))) || any(isinf(vec4(st, dx))) || any(isnan(dy)) || any(isinf(dy))) {
    /* A broken UV map (NaN or infinite coordinates): the tone as flat grey, not NaN pixels. */
    return vec3(1.0 - g_dark);
  }
  float lx = length(dx), ly = length(dy);
  float major = max(lx, ly), minor = min(lx, ly);
  /* The level of detail follows the anisotropy continuously (the samples' count cannot): a level chosen by
   * major / floor(ratio) jumped where the floor did, a seam across a receding floor at each whole ratio.
   * major / (ratio - 1) is as crisp (major / ratio reads finer levels than the samples can average without
   * greying the strokes: the demo's mid-grey share 0.58 against the TAM's own 0.57; now 0.54). */
  float an = clamp(major / max(minor, 1e-12) - 1.0, 1.0, float(MAX_ANISO));
  int n = int(ceil(an - 0.05));
  float rho = log2(max(major / an * obj.level_size_a.x, 1e-12));
  float lod = rho + obj.options.z;
  vec2 axis = lx > ly ? dx : dy;
  /* The octaves: k0 alone, or k0 and k1 with k1's share w1. */
  float k0 = 0.0, k1 = 0.0, w1 = 0.0;
  int pin = 0;
  float hi = level_lod(N_LEVELS - 1);
  if (obj.flags.x > 0.5 && lod < 0.0) {
    float o = min(floor(-lod), OCTAVE_MAX); /* k0's level of detail lod + o lies in (-1, 0] */
    k0 = o;
    k1 = o + 1.0;
    w1 = octave_ramp(-(lod + o));
  }
  else if (obj.flags.x > 0.5 && lod > hi && N_LEVELS > 1) {
    float o = min(floor(lod - hi), OCTAVE_MAX); /* k0's lies in [hi, hi + 1) */
    k0 = -o;
    k1 = -o - 1.0;
    w1 = octave_ramp(lod - o - hi);
    pin = N_LEVELS - 1;
  }
  if (k0 == 0.0 && w1 == 0.0) {
    return hatch_octave(st, axis, n, lod, rho, -1);
  }
  float dark = g_dark;
  vec3 c = vec3(1.0);
  for (int i = 0; i < (w1 > 0.0 && w1 < 1.0 ? 2 : 1); i++) {
    float k = (i == 0 && w1 < 1.0) ? k0 : k1;
    float share = w1 > 0.0 && w1 < 1.0 ? (i == 0 ? 1.0 - w1 : w1) : 1.0;
    float s = exp2(k);
#ifdef SCHEME_BLEND6
    g_dark = dark; /* six-tone weights are per vertex: the octaves mix linearly (see hatch_octave) */
    vec3 b = hatch_octave(octave_st(st, k), axis * s, n, lod + k, rho + k, pin);
    c = i == 0 ? b : mix(c, b, w1);
#else
    g_dark = 1.0 - pow(max(1.0 - dark, 0.0), share);
    c *= hatch_octave(octave_st(st, k), axis * s, n, lod + k, rho + k, pin);
#endif
  }
  g_dark = dark;
  return c;
}

vec2 stroke_xform(vec2 p)
{
  return vec2(dot(obj.uv_xform.xy, p), dot(obj.uv_xform.zw, p));
}

/* Lapped patches (unwrap.py, core/lapped.py): up to three patches overlap at a fragment, each slot with
 * its own coordinates (laid along the surface's direction field) and its weight w_k (summing to 1).  As
 * overlapping tile patches and octaves do (hatch_octave, hatch_at), each slot takes a share of the tone in
 * log-reflectance, 1 - d_k = (1 - d)^w_k, and the reflectances multiply, so no stroke is greyed and the
 * mean tone is kept. */
#define LAPPED_CUT 0.15
vec3 hatch_lapped()
{
  /* Each weight less LAPPED_CUT, renormalized: still continuous (a slot fades out as its weight falls to
   * the cut), but the band where a second slot is drawn narrows to where it holds more than the cut,
   * and most of the surface draws one slot (a second costs as much as the first). */
  vec3 w = max(vec3(v_lap0.z, v_lap1.z, v_lap2.z) - LAPPED_CUT, vec3(0.0));
  w /= max(w.x + w.y + w.z, 1e-8);
  /* A slot's patch can change at a triangle edge, but its derivatives are not broken there: a 2x2 pixel
   * block is shaded for one triangle, its pixels outside it from that triangle's own interpolation. */
  vec2 s0 = stroke_xform(v_lap0.xy), s1 = stroke_xform(v_lap1.xy), s2 = stroke_xform(v_lap2.xy);
  vec2 dx0 = dFdx(s0), dy0 = dFdy(s0), dx1 = dFdx(s1), dy1 = dFdy(s1), dx2 = dFdx(s2), dy2 = dFdy(s2);
  /* Only the slots with a weight, in a loop (see hatch_at). */
  int cnt = int(w.x > 0.0) + int(w.y > 0.0) + int(w.z > 0.0);
  int a0 = w.x > 0.0 ? 0 : (w.y > 0.0 ? 1 : 2);
  int a1 = (a0 == 0 && w.y > 0.0) ? 1 : 2;
  float dark = g_dark;
  vec3 refl = vec3(cnt == 0 ? 1.0 - dark : 1.0);
  for (int i = 0; i < cnt; i++) {
    int a = i == 0 ? a0 : (i == 1 ? a1 : 2);
    vec2 s = a == 0 ? s0 : (a == 1 ? s1 : s2);
    vec2 sx = a == 0 ? dx0 : (a == 1 ? dx1 : dx2);
    vec2 sy = a == 0 ? dy0 : (a == 1 ? dy1 : dy2);
#ifdef SCHEME_BLEND6
    /* Six-tone weights are per vertex: the slots mix linearly (see hatch_octave). */
    refl = (i == 0 ? vec3(0.0) : refl) + w[a] * hatch_at(s, sx, sy);
#else
    g_dark = 1.0 - pow(max(1.0 - dark, 0.0), w[a]);
    refl *= hatch_at(s, sx, sy);
#endif
  }
  g_dark = dark;
  return refl;
}

void main()
{
  /* OPAQUE: the variant of surfaces that cut nothing; without a discard, llvmpipe tests and writes depth
   * before shading. */
#ifndef OPAQUE
  if (surface_cut(v_tuv)) {
    discard;
  }
#endif
  if (holdout > 0.5) {
    frag_color = vec4(0.0); /* a hole in the film, as EEVEE's holdout: it hides what lies behind */
    return;
  }
  vec3 N = normalize(v_wnor);
  if (!gl_FrontFacing) {
    N = -N;
  }
  vec3 light = v_light;
  if (obj.options.x > 0.5) {
    /* Per-pixel lighting. */
    light = lights_at(N, v_wpos);
  }
  g_dark = tone_at(N, light, albedo_at(v_slot, v_opos, v_muv), modulation_at(v_muv, dFdx(v_muv), dFdy(v_muv)),
                   emission_at(v_slot));

  vec3 refl;
  if (v_lap0.z + v_lap1.z + v_lap2.z > 0.5) {
    /* Lapped patches: their weights sum to 1 wherever the mesh has them, 0 elsewhere (mesh_batches). */
    refl = hatch_lapped();
  }
  else if (obj.options.y > 0.5) {
    /* No UV map: box (triplanar) projection from object coordinates. A high power keeps the band where
     * two projections blend (and grey each other's strokes) narrow. */
    vec3 w = pow(abs(normalize(v_onor)), vec3(16.0));
    w /= max(w.x + w.y + w.z, 1e-8);
    vec2 s0 = stroke_xform(v_opos.yz), s1 = stroke_xform(v_opos.xz), s2 = stroke_xform(v_opos.xy);
    vec2 dx0 = dFdx(s0), dy0 = dFdy(s0), dx1 = dFdx(s1), dy1 = dFdy(s1), dx2 = dFdx(s2), dy2 = dFdy(s2);
    /* Skip faint projections; renormalize the rest so tone is kept. */
    w *= step(vec3(0.02), w);
    w /= max(w.x + w.y + w.z, 1e-8);
    /* Only the projections with a weight, in a loop (see hatch_at): one where a single one is left. */
    int cnt = int(w.x > 0.0) + int(w.y > 0.0) + int(w.z > 0.0);
    int a0 = w.x > 0.0 ? 0 : (w.y > 0.0 ? 1 : 2);
    int a1 = (a0 == 0 && w.y > 0.0) ? 1 : 2;
    refl = vec3(0.0);
    for (int i = 0; i < cnt; i++) {
      int a = i == 0 ? a0 : (i == 1 ? a1 : 2);
      vec2 s = a == 0 ? s0 : (a == 1 ? s1 : s2);
      vec2 sx = a == 0 ? dx0 : (a == 1 ? dx1 : dx2);
      vec2 sy = a == 0 ? dy0 : (a == 1 ? dy1 : dy2);
      refl += w[a] * hatch_at(s, sx, sy);
    }
  }
  else {
    vec2 st = stroke_xform(v_uv);
    if (obj.tile_vary.x > 0.5) {
      /* The UV island's own tile offset and 0 or 180 degree turn (mesh_batches / uv_islands.py): strokes
       * run on inside an island, islands that share UVs show different parts of the tile. */
      st = v_island.z * st + v_island.xy;
    }
    refl = hatch_at(st, dFdx(st), dFdy(st));
  }

  vec3 color;
  if (obj.options.w > 0.5) {
    color = refl * scene.paper.rgb; /* colour TAM: coloured ink on the paper */
  }
  else {
    color = mix(scene.ink.rgb, scene.paper.rgb, refl.r);
  }
  if (scene.info.z > 0.5) {
    /* Viewport: scene-linear, for Blender's display transform (its measured inverse). */
    color = scene_linear_of(color);
  }
  frag_color = vec4(color, 1.0);
}
