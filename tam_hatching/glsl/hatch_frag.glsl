/* Shared fragment stage: tone, parameterization (UV map or box projection), level of detail, output.
 * The scheme file included before this one defines `vec3 scheme_level(int level, vec2 tile_uv)`, returning
 * reflectance relative to white paper (1 = paper), reading the globals g_dark / v_w0 / v_w1. */

float level_lod(int l)
{
  return l < 4 ? obj.level_lod_a[l] : obj.level_lod_b[l - 4];
}

/* Texels of the finest level per screen pixel -> the two levels to blend (clamped at both ends), and the
 * blend weight of the coarser one. */
int level_of(float rho, out float f)
{
  float lod = log2(max(rho, 1e-12)) + obj.options.z;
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

/* Repetition: stroke space is cut into patches about TILE_PATCH tiles across (cells of a jittered grid,
 * with wavy borders), each reading the TAM at its own random offset, turned by up to TILE_TURN radians
 * either way, plus 0 or 180 degrees (which keeps stroke directions): within a patch strokes stay whole,
 * and patch to patch their angle varies a little, as in hand hatching.  Every patch shows the pixel's tone
 * from the same TAM, so tone is kept.  Returns (offset, cos, sin) for levels_at. */
#define TILE_PATCH 2.0
#define TILE_TURN 0.14
vec2 hash22(vec2 p)
{
  vec3 p3 = fract(vec3(p.xyx) * vec3(0.1031, 0.1030, 0.0973));
  p3 += dot(p3, p3.yzx + 33.33);
  return fract((p3.xx + p3.yz) * p3.zy);
}

vec4 tile_variant(vec2 st)
{
  if (obj.tile_vary.x < 0.5) {
    return vec4(obj.tile_vary.yz, 1.0, 0.0);
  }
  vec2 p = st / TILE_PATCH;
  p += 0.25 * sin(p.yx * vec2(2.7, 2.3) + obj.tile_vary.w);
  vec2 c = floor(p), id = c;
  float best = 1e20;
  for (int j = -1; j <= 1; j++) {
    for (int i = -1; i <= 1; i++) {
      vec2 g = c + vec2(i, j);
      vec2 q = g + 0.15 + 0.7 * hash22(g + obj.tile_vary.w);
      float d = dot(p - q, p - q);
      if (d < best) {
        best = d;
        id = g;
      }
    }
  }
  vec2 h = hash22(id * 1.618 + obj.tile_vary.w + 7.0);
  vec2 r = hash22(id.yx + 3.0);
  float a = (2.0 * r.x - 1.0) * TILE_TURN + (r.y < 0.5 ? 3.14159265 : 0.0);
  return vec4(obj.tile_vary.yz + h, cos(a), sin(a));
}

vec3 levels_at(int l0, float f, vec2 st, vec4 v)
{
  vec2 t = fract(vec2(v.z * st.x - v.w * st.y, v.w * st.x + v.z * st.y) + v.xy);
  vec3 c = scheme_level(l0, t);
  if (f > 0.0) {
    c = mix(c, scheme_level(l0 + 1, t), f);
  }
  return c;
}

/* Anisotropic level of detail: where the pixel's footprint is long and thin (a surface seen at a grazing
 * angle), up to MAX_ANISO samples spread along its long axis, each at the level of detail of the short
 * axis (or of the long one / MAX_ANISO where it is longer still), instead of one blurred sample at the
 * level of the long axis. */
#define MAX_ANISO 4
vec3 hatch_at(vec2 st, vec2 dx, vec2 dy)
{
  float lx = length(dx), ly = length(dy);
  float major = max(lx, ly), minor = min(lx, ly);
  int n = int(clamp(floor(major / max(minor, 1e-12)), 1.0, float(MAX_ANISO)));
  float f;
  int l0 = level_of(major / float(n) * obj.level_size_a.x, f);
  vec4 v = tile_variant(st);
  vec2 axis = lx > ly ? dx : dy;
  /* A loop of n, not MAX_ANISO guarded steps: on a SIMD rasterizer (llvmpipe) masked-off code still runs,
   * a loop runs only as often as the pixels drawn together need. */
  vec3 c = vec3(0.0);
  for (int i = 0; i < n; i++) {
    c += levels_at(l0, f, st + axis * ((float(i) + 0.5) / float(n) - 0.5), v);
  }
  return c / float(n);
}

vec2 stroke_xform(vec2 p)
{
  return vec2(dot(obj.uv_xform.xy, p), dot(obj.uv_xform.zw, p));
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
  g_dark = tone_at(N, light, albedo_at(v_slot, v_opos, v_muv), modulation_at(v_muv, dFdx(v_muv), dFdy(v_muv)));

  vec3 refl;
  if (obj.options.y > 0.5) {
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
