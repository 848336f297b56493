/* Clip-space position of a hatched vertex, shared by the hatch pass (hatch_vert.glsl) and its depth prepass
 * (prepass_vert.glsl): the prepass's depths are what the hatch pass's fragments are tested against, so the
 * two must agree to the bit. */
invariant gl_Position;

vec4 clip_position(vec4 world)
{
  return scene.view_proj * world;
}

/* The object's matrices and tile offset: per instance in the instanced variants (shaders.INSTANCES objects
 * per draw, packed as ObjectData packs one), else the draw's ObjectData. */
#ifdef INSTANCED
#  define OBJECT_MODEL inst.model[gpu_InstanceIndex]
#  define OBJECT_NORMAL inst.normal[gpu_InstanceIndex]
#  define OBJECT_TILE inst.tile[gpu_InstanceIndex]
#else
#  define OBJECT_MODEL obj.model
#  define OBJECT_NORMAL obj.normal_matrix
#  define OBJECT_TILE obj.tile_vary
#endif

vec4 world_position()
{
  return OBJECT_MODEL * vec4(pos, 1.0);
}
