/* Shadow map pass: depth of the key light's view, written as colour. */
void main()
{
  vec4 s = shadow_view_proj * (ModelMatrix * vec4(pos, 1.0));
  v_depth = s.z / s.w * 0.5 + 0.5;
  gl_Position = s;
}
