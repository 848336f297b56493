/* Per-frame data shared by every hatching draw (std140 uniform buffer, filled by shaders.pack_scene_data).
 * MAX_LIGHTS is substituted by shaders.py before compilation. */
struct SceneData {
  mat4 view_proj;
  vec4 camera_pos;            /* xyz; w = 1 perspective, 0 orthographic */
  vec4 camera_dir;            /* xyz: direction the camera looks along */
  vec4 paper;                 /* rgb, display-referred */
  vec4 ink;                   /* rgb, display-referred */
  vec4 shadow_params;         /* x: shadows on, yz: one texel of the shadow atlas (uv), w: shadow strength */
  vec4 info;                  /* x: light count, y: shadowed light count, z: output scene-linear,
                               * w: tone model (0 simple N.L, 1 scene lighting) */
  vec4 display;               /* x: display value of scene-linear 0 (the view transform's black),
                               * y: the colour lookup of the display luma is bound (luma_lut) */
  vec4 world_sh[9];           /* rgb: world light as diffuse SH coefficients (scene model) */
  vec4 light_pos[MAX_LIGHTS]; /* xyz position; w: type 0 sun, 1 point, 2 spot, 3 area */
  vec4 light_dir[MAX_LIGHTS]; /* xyz: direction the light shines along; w: strength (see scene_tone.py) */
  vec4 light_spot[MAX_LIGHTS];/* x: cos(spot_size / 2), y: 1 / blend width in cosine, z: has a shadow map,
                               * w: soft falloff radius^2 */
  vec4 light_color[MAX_LIGHTS];  /* rgb factor (scene model) */
  vec4 light_axis_x[MAX_LIGHTS]; /* area: X axis times half the size */
  vec4 light_axis_y[MAX_LIGHTS]; /* area: Y axis times half the size */
  vec4 light_shadow[MAX_LIGHTS]; /* x: first shadow view (-1: no shadow), y: views (1, or 6 for a cube),
                                  * z: texel size in world units (per unit of distance for a perspective
                                  * map), w: 1 / depth range (the stored depth is linear, see depth_vert) */
  mat4 shadow_views[MAX_SHADOW_VIEWS]; /* world -> shadow atlas coordinates (xy; z for orthographic maps) */
  vec4 shadow_rects[MAX_SHADOW_VIEWS]; /* the view's tile in the atlas: x0, y0, x1, y1 (uv) */
};

/* Per-draw data of one object (std140 uniform buffer, filled by shaders.pack_object_data). */
struct ObjectData {
  mat4 model;
  mat4 normal_matrix;         /* inverse transpose of model (upper 3x3 used) */
  vec4 uv_xform;              /* rows of the 2x2 UV -> stroke space matrix (scale, rotation) */
  vec4 tone_params;           /* gamma, contrast, offset, ambient */
  vec4 options;               /* x: per-pixel lighting, y: box projection, z: lod bias, w: colour TAM */
  vec4 modulation;            /* x: strength of the modulation image, yz: its size, w: its last mip level */
  vec4 level_size_a;          /* texels of levels 0..3 */
  vec4 level_size_b;          /* levels 4..5 */
  vec4 level_lod_a;           /* log2(size0 / size_l), levels 0..3 */
  vec4 level_lod_b;
  vec4 six_tones_a;           /* blend6: darkness of tone images 0..3 */
  vec4 six_tones_b;           /* 4..5 */
  vec4 albedo_params;         /* x: 1 albedo image, 2 checker; y: looked up at the position (else muv); z: checker scale */
  vec4 texspace_lo;           /* albedo texture coordinates = (position or (muv, 0) - lo) * inv */
  vec4 texspace_inv;
  vec4 slot_albedo[MAX_SLOTS];/* rgb: base colour of material slot i (scene-linear), w: times the image */
  vec4 slot_add[MAX_SLOTS];   /* rgb: added after the image (a Mix node's constant side) */
  vec4 slot_emission[MAX_SLOTS]; /* rgb: light the slot's material gives off (scene-linear), w: lamp share */
  vec4 tile_vary;             /* x: patches on, yz: the object's tile offset, w: the object's patch seed */
  vec4 flags;                 /* x: infinite zoom on (octaves of the TAM beyond its levels, hatch_frag.glsl),
                               * y: the lights that reach the object (light linking), bit i for light i */
  vec4 edge_tones[EDGE_VEC4S]; /* per level, the darkness to look it up at where magnified (lib_edge.glsl) */
};
