/* Depth prepass of the hatch pass (pipeline.Drawer.draw_items): depth only, the same positions. */
void main()
{
  gl_Position = clip_position(world_position());
}
