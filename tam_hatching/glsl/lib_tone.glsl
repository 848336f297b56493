/* Scene lights -> tone.  Mirrors scene_tone.py (the numpy reference); keep the two in step. */

float g_dark; /* darkness of the current fragment, set by main() before the scheme samples */
float g_rho;  /* log2(texels of the finest level per pixel), set by hatch_at (plus the bias: its level of detail) */

vec3 view_vector(vec3 P)
{
  /* Unit vector from the surface toward the eye. */
  if (scene.camera_pos.w > 0.5) {
    return normalize(scene.camera_pos.xyz - P);
  }
  return -scene.camera_dir.xyz;
}

/* Shadow map lookup of light i: 1 = lit, 0 = in its shadow.  3x3 PCF over linear depth stored as colour in
 * one atlas; a point light's six cube faces are six tiles, the face picked by the major axis. */
float light_shadow(int i, vec3 P, vec3 N)
{
  vec4 ls = scene.light_shadow[i];
  if (scene.shadow_params.x < 0.5 || ls.x < -0.5) {
    return 1.0;
  }
  vec3 lpos = scene.light_pos[i].xyz;
  bool radial = scene.light_pos[i].w > 0.5; /* perspective map: depth is distance from the light */
  float texel = radial ? ls.z * length(P - lpos) : ls.z;
  /* Normal offset of 1.5 texels against acne on surfaces grazing the light. */
  vec3 Q = P + N * (1.5 * texel);
  int v = int(ls.x + 0.5);
  vec3 d = Q - lpos;
  if (ls.y > 1.5) {
    vec3 a = abs(d);
    v += (a.x >= a.y && a.x >= a.z) ? (d.x > 0.0 ? 0 : 1) : (a.y >= a.z ? (d.y > 0.0 ? 2 : 3) : (d.z > 0.0 ? 4 : 5));
  }
  vec4 s = scene.shadow_views[v] * vec4(Q, 1.0);
  vec2 uv = s.xy / s.w;
  vec4 r = scene.shadow_rects[v];
  float z = radial ? length(d) * ls.w : s.z / s.w;
  if (s.w <= 0.0 || any(lessThan(uv, r.xy)) || any(greaterThan(uv, r.zw)) || z > 1.0) {
    return 1.0; /* outside the map: nothing there casts a shadow */
  }
  float bias = 1.5 * texel * ls.w;
  vec2 t = scene.shadow_params.yz;
  vec2 lo = r.xy + 0.5 * t, hi = r.zw - 0.5 * t;
  float lit = 0.0;
  for (int y = -1; y <= 1; y++) {
    for (int x = -1; x <= 1; x++) {
      float stored = textureLod(shadow_map, clamp(uv + vec2(x, y) * t, lo, hi), 0.0).r;
      lit += (z - bias <= stored) ? 1.0 : 0.0;
    }
  }
  return mix(1.0, lit / 9.0, scene.shadow_params.w);
}

/* Lambert's formula: one edge's share of the form factor to a polygon (vertices as unit vectors). */
float ff_edge(vec3 a, vec3 b, vec3 N)
{
  vec3 c = cross(a, b);
  float l = length(c);
  return l > 1e-9 ? acos(clamp(dot(a, b), -1.0, 1.0)) * dot(c, N) / l : 0.0;
}

/* Form factor from (P, N) to the rectangle C +- X +- Y, seen from its -Z side; clamped at 0. */
float rect_form_factor(vec3 P, vec3 N, vec3 C, vec3 X, vec3 Y)
{
  vec3 v0 = normalize(C - X - Y - P), v1 = normalize(C + X - Y - P);
  vec3 v2 = normalize(C + X + Y - P), v3 = normalize(C - X + Y - P);
  float f = ff_edge(v0, v1, N) + ff_edge(v1, v2, N) + ff_edge(v2, v3, N) + ff_edge(v3, v0, N);
  return max(f, 0.0) * (0.5 / 3.14159265);
}

/* Whether light i reaches the object (light linking: scene_tone.light_mask). */
bool light_reaches(int i)
{
  return ((uint(obj.flags.y) >> uint(i)) & 1u) != 0u;
}

/* Light from all lights, each times its shadow where it has a map.  Simple model: units of "full light" (rgb
 * equal); scene model: what a white Lambertian surface shows, RGB (scene_tone.py). */
vec3 lights_at(vec3 N, vec3 P)
{
  vec3 acc = vec3(0.0);
  bool scene_model = scene.info.w > 0.5;
  int n = int(scene.info.x + 0.5);
  for (int i = 0; i < MAX_LIGHTS; i++) {
    if (i >= n) {
      break;
    }
    vec4 lp = scene.light_pos[i];
    vec4 ld = scene.light_dir[i];
    vec4 ls = scene.light_spot[i];
    int type = int(lp.w + 0.5);
    float e;
    if (type == 0) {
      e = clamp(dot(N, -ld.xyz), 0.0, 1.0) * ld.w;
    }
    else if (type == 3 && scene_model) {
      bool front = dot(P - lp.xyz, ld.xyz) > 0.0;
      e = front ? rect_form_factor(P, N, lp.xyz, scene.light_axis_x[i].xyz, scene.light_axis_y[i].xyz) * ld.w :
                  0.0;
    }
    else {
      vec3 d = lp.xyz - P;
      float r2 = max(dot(d, d), 1e-8);
      vec3 L = d * inversesqrt(r2);
      float E = ld.w / (r2 + ls.w);
      float c = dot(-L, ld.xyz);
      if (type == 2) {
        E *= smoothstep(0.0, 1.0, (c - ls.x) * ls.y);
      }
      else if (type == 3) {
        E *= max(c, 0.0);
      }
      e = clamp(dot(N, L), 0.0, 1.0) * E;
    }
    if (e > 0.0 && light_reaches(i)) {
      acc += e * scene.light_color[i].rgb * light_shadow(i, P, N);
    }
  }
  return acc;
}

/* Scene model: the world's light at normal N (diffuse SH, bands 0-2). */
vec3 world_at(vec3 N)
{
  vec3 c = 0.282095 * scene.world_sh[0].rgb;
  c += 0.488603 * (N.y * scene.world_sh[1].rgb + N.z * scene.world_sh[2].rgb + N.x * scene.world_sh[3].rgb);
  c += 1.092548 * (N.x * N.y * scene.world_sh[4].rgb + N.y * N.z * scene.world_sh[5].rgb +
                   N.x * N.z * scene.world_sh[7].rgb);
  c += 0.315392 * (3.0 * N.z * N.z - 1.0) * scene.world_sh[6].rgb;
  c += 0.546274 * (N.x * N.x - N.y * N.y) * scene.world_sh[8].rgb;
  return max(c, vec3(0.0));
}

/* The scene's view transform (measured, color_management.py): row 0 of display_curve holds display values
 * at CURVE_SIZE points even in log2 of scene-linear over [CURVE_LOG2_MIN, CURVE_LOG2_MAX]; row 1 holds
 * log2 of the inverse at CURVE_SIZE display values even over [0, 1]. */
float display_of(float x)
{
  float lo = exp2(CURVE_LOG2_MIN);
  float t = clamp((log2(max(x, lo)) - CURVE_LOG2_MIN) / (CURVE_LOG2_MAX - CURVE_LOG2_MIN), 0.0, 1.0);
  float y = textureLod(display_curve, vec2((t * float(CURVE_SIZE - 1) + 0.5) / float(CURVE_SIZE), 0.25), 0.0).r;
  return x < lo ? mix(scene.display.x, y, max(x, 0.0) / lo) : y;
}

vec3 display_of(vec3 c)
{
  return vec3(display_of(c.r), display_of(c.g), display_of(c.b));
}

/* Display luma of scene-linear colour c: the grey curve per channel, plus the colour lookup's correction
 * where the view transform mixes channels (AgX: color_management.luma_correction; scene.display.y). */
float display_luma(vec3 c)
{
  float y = dot(display_of(c), vec3(0.2126, 0.7152, 0.0722));
  if (scene.display.y > 0.5) {
    vec3 lc = log2(max(c, vec3(exp2(LUT_LOG2_MIN))));
    vec3 t = clamp((lc - LUT_LOG2_MIN) / (LUT_LOG2_MAX - LUT_LOG2_MIN), 0.0, 1.0);
    y += textureLod(luma_lut, (t * float(LUT_N - 1) + 0.5) / float(LUT_N), 0.0).r;
  }
  return y;
}

/* Display value -> the scene-linear value the view transform shows as it (lib_display.glsl). */
float scene_linear_of(float y)
{
  return scene_linear_at(y, scene.display.x);
}

vec3 scene_linear_of(vec3 c)
{
  return vec3(scene_linear_of(c.r), scene_linear_of(c.g), scene_linear_of(c.b));
}

/* Blender's Checker Texture: 1 or 0 (its two colours are the slot's albedo and add). */
float checker_at(vec3 co, float scale)
{
  vec3 p = (co * scale + 0.000001) * 0.999999;
  ivec3 i = ivec3(abs(floor(p))) & 1;
  return (i.x == i.y) == (i.z == 1) ? 1.0 : 0.0;
}

/* Scene model: the material's albedo at a surface point (per material slot, times the base-colour
 * texture: an image or a checker, looked up at (source - lo) * inv, the source the object position or UV). */
vec3 albedo_at(float slot, vec3 opos, vec2 muv)
{
  int s = clamp(int(slot + 0.5), 0, MAX_SLOTS - 1);
  vec4 a = obj.slot_albedo[s];
  vec3 c = a.rgb;
  if (a.w > 0.5 && obj.albedo_params.x > 0.5) {
    vec3 co = ((obj.albedo_params.y > 0.5 ? opos : vec3(muv, 0.0)) - obj.texspace_lo.xyz) * obj.texspace_inv.xyz;
    c *= obj.albedo_params.x > 1.5 ? vec3(checker_at(co, obj.albedo_params.z)) :
                                     textureLod(modulation_image, co.xy, 0.0).rgb;
  }
  return c + obj.slot_add[s].rgb;
}

/* obj.tone_params: x gamma, y contrast, z offset, w ambient.  Identity: (1, 1, 0, 0). */
float tone_curve(float d)
{
  d = 1.0 - pow(clamp(1.0 - d, 0.0, 1.0), obj.tone_params.x);
  d = (d - 0.5) * obj.tone_params.y + 0.5 + obj.tone_params.z;
  return clamp(d, 0.0, 1.0);
}

/* Simple model: tone from light in units of full light. */
float darkness_from_light(float light, float mod_factor)
{
  float I = clamp(obj.tone_params.w + light, 0.0, 1.0) * mod_factor;
  return tone_curve(1.0 - I);
}

/* Darkness of a surface point under either model (light from lights_at, shadows included). */
/* rgb: the light a slot's material gives off; w: the share of the lamps' light its surface shows (a metal
 * or glass shows the world it reflects or lets through, not a lamp's diffuse light: scene_shading). */
vec4 emission_at(float slot)
{
  return obj.slot_emission[clamp(int(slot + 0.5), 0, MAX_SLOTS - 1)];
}

float tone_at(vec3 N, vec3 light, vec3 albedo, float mod_factor, vec4 emission)
{
  if (scene.info.w < 0.5) {
    return darkness_from_light(light.g, mod_factor);
  }
  vec3 E = light * emission.w + world_at(N) + vec3(obj.tone_params.w);
  vec3 c = albedo * mod_factor * E + emission.rgb;
  return tone_curve(1.0 - clamp(display_luma(c), 0.0, 1.0));
}

/* Luminance of mip level k of the modulation image.  The texture holds the whole pyramid (made by
 * gpu_textures.modulation_pyramid): level 0 at the left, levels 1, 2, ... stacked from the bottom in a
 * column to its right, each with a one-texel wrapped border (the image repeats). */
float modulation_level(vec2 muv, int k)
{
  vec2 base = obj.modulation.yz;
  vec2 size = max(floor(base * exp2(-float(k))), vec2(1.0));
  vec2 origin = vec2(0.0);
  if (k > 0) {
    origin.x = base.x + 2.0;
    for (int j = 1; j < k; j++) {
      origin.y += max(floor(base.y * exp2(-float(j))), 1.0) + 2.0;
    }
  }
  vec2 p = origin + 1.0 + fract(muv) * size;
  return textureLod(modulation_image, p / vec2(textureSize(modulation_image, 0)), 0.0).r;
}

/* Light factor of the modulation image; dx, dy: screen derivatives of muv, which pick and blend the two
 * mip levels nearest one texel per pixel (zero in the vertex stage: the finest level). */
float modulation_at(vec2 muv, vec2 dx, vec2 dy)
{
#ifndef MODULATION
  return 1.0; /* the variant of objects without a modulation image (see shaders.get_hatch_shader) */
#endif
  if (obj.modulation.x <= 0.0) {
    return 1.0;
  }
  vec2 base = obj.modulation.yz;
  float rho = max(length(dx * base), length(dy * base));
  float lod = clamp(log2(max(rho, 1e-8)), 0.0, obj.modulation.w);
  int k = int(lod);
  float lum = modulation_level(muv, k);
  float f = lod - float(k);
  if (f > 0.0) {
    lum = mix(lum, modulation_level(muv, k + 1), f);
  }
  return mix(1.0, lum, obj.modulation.x);
}

/* Tiles carry a one-texel wrapped border, so clamp-to-edge filtering still wraps. */
float level_size(int l)
{
  return l < 4 ? obj.level_size_a[l] : obj.level_size_b[l - 4];
}

/* log2(size of the finest level / size of level l) */
float level_lod(int l)
{
  return l < 4 ? obj.level_lod_a[l] : obj.level_lod_b[l - 4];
}

/* Level l's tile at t in [0, 1) (edge taps may stray a little beyond): coordinates in the atlas of all
 * levels (gpu_textures.atlas_origins: the finest at the left, the others stacked in a column to its right),
 * kept within the level's own texels as clamp-to-edge kept a texture of its own. */
vec2 tile_coord(int l, vec2 t)
{
  float s = level_size(l);
  vec2 p = clamp(t * s + 1.0, vec2(0.5), vec2(s + 1.5));
  if (l > 0) {
    p.x += level_size(0) + 2.0;
    for (int j = 1; j < l; j++) {
      p.y += level_size(j) + 2.0;
    }
  }
  return p / vec2(textureSize(tam_atlas, 0).xy);
}

vec4 fetch_tam(vec2 p, float z)
{
  return textureLod(tam_atlas, vec3(p, z), 0.0);
}
