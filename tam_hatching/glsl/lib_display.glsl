/* Display value -> the scene-linear value the view transform shows as it; `black`, the display value of
 * scene-linear 0, stays 0.  Row 1 of display_curve (color_management.py) holds log2 of the inverse at
 * CURVE_SIZE display values even over [0, 1]. */
float scene_linear_at(float y, float black)
{
  float t = clamp(y, 0.0, 1.0);
  float l = textureLod(display_curve, vec2((t * float(CURVE_SIZE - 1) + 0.5) / float(CURVE_SIZE), 0.75), 0.0).r;
  return t <= black ? 0.0 : exp2(l);
}
