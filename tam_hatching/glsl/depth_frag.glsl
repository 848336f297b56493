/* Linear depth as colour: distance / far for a perspective view (the same on every cube face, per fragment
 * since distance is not linear across a triangle), the projected depth in [0, 1] for an orthographic one. */
void main()
{
  /* OPAQUE: the variant of surfaces that cut nothing; without a discard, llvmpipe tests and writes depth
   * before shading. */
#ifndef OPAQUE
  if (surface_cut(v_tuv)) {
    discard;
  }
#endif
  float d = shadow_proj.w > 0.0 ? length(v_lpos) * shadow_proj.w : (shadow_proj.y * v_lpos.z + shadow_proj.z) * 0.5 + 0.5;
  frag_color = vec4(d, d, d, 1.0);
}
