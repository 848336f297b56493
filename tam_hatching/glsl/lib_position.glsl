/* Clip-space position of a hatched vertex, shared by the hatch pass (hatch_vert.glsl) and its depth prepass
 * (prepass_vert.glsl): the prepass's depths are what the hatch pass's fragments are tested against, so the
 * two must agree to the bit. */
invariant gl_Position;

vec4 clip_position(vec4 world)
{
  return scene.view_proj * world;
}

vec4 world_position()
{
#ifdef INSTANCED
  /* The instanced prepass (shaders.get_prepass_shader): the same matrices, packed alike. */
  return inst.model[gpu_InstanceIndex] * vec4(pos, 1.0);
#else
  return obj.model * vec4(pos, 1.0);
#endif
}
