/* Shared vertex stage of the three schemes. */
void main()
{
  vec4 wp = world_position();
  v_wpos = wp.xyz;
  v_wnor = normalize(mat3(OBJECT_NORMAL) * nor);
  v_tile = OBJECT_TILE.yzw;
  v_opos = pos;
  v_onor = nor;
  v_uv = uv;
  v_muv = muv;
  v_tuv = tuv;
  v_slot = slot;
  v_island = island;
  v_lap0 = lap0;
  v_lap1 = lap1;
  v_lap2 = lap2;
  gl_Position = clip_position(wp);

  /* Gouraud tone: light at the vertex with the normal turned toward the viewer (open meshes). */
  vec3 N = v_wnor;
  if (dot(N, view_vector(wp.xyz)) < 0.0) {
    N = -N;
  }
#ifdef SCHEME_BLEND6
  v_light = lights_at(N, wp.xyz); /* the vertex tone below needs it, per-pixel lighting or not */
#else
  /* With per-pixel lighting the fragment stage computes the light itself, and the vertex's is never read:
   * leave out its shadow lookups (a branch on a uniform, which llvmpipe skips: about 4 % of the demo's
   * frame). */
  v_light = vec3(0.0);
  if (obj.options.x < 0.5) {
    v_light = lights_at(N, wp.xyz);
  }
#endif

#ifdef SCHEME_BLEND6
  /* Praun 2001: blend weights of white + 6 tones from the VERTEX tone, interpolated across the triangle. */
  float d = tone_at(N, v_light, albedo_at(slot, pos, muv), modulation_at(muv, vec2(0.0), vec2(0.0)),
                    emission_at(slot));
  float k[7] = float[7](0.0, obj.six_tones_a.x, obj.six_tones_a.y, obj.six_tones_a.z, obj.six_tones_a.w, obj.six_tones_b.x,
                        obj.six_tones_b.y);
  float w[7] = float[7](0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
  if (d >= k[6]) {
    w[6] = 1.0;
  }
  else {
    for (int i = 0; i < 6; i++) {
      if (d < k[i + 1]) {
        float f = (d - k[i]) / max(k[i + 1] - k[i], 1e-6);
        w[i] = 1.0 - f;
        w[i + 1] = f;
        break;
      }
    }
  }
  v_w0 = vec4(w[0], w[1], w[2], w[3]);
  v_w1 = vec4(w[4], w[5], w[6], 0.0);
#endif
}
