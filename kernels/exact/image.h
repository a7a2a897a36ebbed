/* image (host/include/accumcl/objects/sprite.hpp) under exact integration.
 * The nearest texel changes only on the texel grid: edge 0 is the point's x
 * in texels from the sprite's left side, edge 1 its y from the top, each with
 * the levels m (the sides included). */
EXACT_FN int image_edge_count(EXACT_GLOBAL const ExactObject* o) { return 2; }

EXACT_FN ExactLevels image_edge_levels(EXACT_GLOBAL const ExactObject* o, int e, double x,
                                         double y) {
  return exact_levels1(1.0, 0.0);
}

EXACT_FN double image_edge(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                           double y, double t) {
  const ExactFrame f = exact_frame(o, x, y, t);
  return e == 0 ? exact_local_x(f) + 0.5 * o->param[0] : exact_local_y(f) + 0.5 * o->param[1];
}

EXACT_FN double image_edge_rate(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                                double y, double a, double b) {
  return exact_local_rate(exact_rates(o, x, y, a, b));
}

/* A bound on |g''| over [a, b] (the bracket test's second order). */
EXACT_FN double image_edge_bend(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                                double y, double a, double b) {
  return exact_local_bend(exact_rates(o, x, y, a, b));
}

EXACT_FN int image_edge_poly(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                             double y, double* c) {
  return exact_local_poly(o, x, y, e, 0.5 * o->param[e], c);
}

EXACT_NO_EDGE_NEXT(image)
EXACT_NO_EDGE_SWEEP(image)
EXACT_NO_EDGE_ROOT(image)
EXACT_NO_HINT(image)

EXACT_FN void image_cover(EXACT_GLOBAL const ExactObject* o, ExactData data, const ExactHint* hint,
                          double x, double y, double t, ExactRgb* c) {
  const ExactFrame f = exact_frame(o, x, y, t);
  const double w = o->param[0], h = o->param[1];
  const double lx = exact_local_x(f) + 0.5 * w, ly = exact_local_y(f) + 0.5 * h;
  if (lx < 0.0 || ly < 0.0 || lx >= w || ly >= h) return;
  const int iw = (int)w, ih = (int)h, ch = o->count;
  const int tx = exact_mini((int)lx, iw - 1), ty = exact_mini((int)ly, ih - 1);
  EXACT_GLOBAL const float* tex = data.texels + o->first + (ty * iw + tx) * ch;
  ExactRgb tc;
  double alpha = 1.0;
  if (ch <= 2) {
    tc.r = tc.g = tc.b = tex[0];
    if (ch == 2) alpha = tex[1];
  } else {
    tc.r = tex[0];
    tc.g = tex[1];
    tc.b = tex[2];
    if (ch == 4) alpha = tex[3];
  }
  c->r = c->r * (1.0 - alpha) + tc.r * alpha;
  c->g = c->g * (1.0 - alpha) + tc.g * alpha;
  c->b = c->b * (1.0 - alpha) + tc.b * alpha;
}
