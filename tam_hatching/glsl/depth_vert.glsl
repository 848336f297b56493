/* Shadow map pass.  light_model_view: object -> the light's view (rigid, so lengths are distances from the
 * light); shadow_proj: x the xy scale, y and z the depth row (z = y * view z + z), w 1 / far for a
 * perspective view (0: orthographic). */
void main()
{
#ifdef INSTANCED
  /* The instanced variant: light_model_view is the light's view alone. */
  vec4 p = light_model_view * (inst.model[gpu_InstanceIndex] * vec4(pos, 1.0));
#else
  vec4 p = light_model_view * vec4(pos, 1.0);
#endif
  v_lpos = p.xyz;
  float z = shadow_proj.y * p.z + shadow_proj.z;
  gl_Position = shadow_proj.w > 0.0 ? vec4(p.xy * shadow_proj.x, z, -p.z) : vec4(p.xy * shadow_proj.x, z, 1.0);
  v_tuv = tuv;
}
