void main()
{
  frag_color = vec4(v_depth, v_depth, v_depth, 1.0);
}
