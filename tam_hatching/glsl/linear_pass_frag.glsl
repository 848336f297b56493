/* The Rendered viewport's image, drawn in display values as F12 draws it (so anti-aliased line edges
 * blend as in the render), to scene-linear for Blender's display transform. */
void main()
{
  vec4 c = texelFetch(image, ivec2(gl_FragCoord.xy), 0);
  frag_color = vec4(scene_linear_at(c.r, display_black),
                    scene_linear_at(c.g, display_black),
                    scene_linear_at(c.b, display_black),
                    c.a);
}
