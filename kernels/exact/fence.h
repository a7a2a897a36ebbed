/* fence (host/include/accumcl/objects/fence.hpp) under exact integration.
 * Covered when frac(s / period) < duty, s the point's coordinate along the
 * fence's normal from a slat's left edge: one edge, s, with the levels
 * m * period and m * period + duty * period. */
EXACT_FN int fence_edge_count(EXACT_GLOBAL const ExactObject* o) { return 1; }

EXACT_FN ExactLevels fence_edge_levels(EXACT_GLOBAL const ExactObject* o, int e, double x,
                                         double y) {
  ExactLevels L = exact_levels1(o->param[0], 0.0);
  L.offsets[1] = o->param[1] * o->param[0];
  L.count = 2;
  return L;
}

EXACT_FN double fence_edge(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                           double y, double t) {
  return exact_local_x(exact_frame(o, x, y, t));
}

EXACT_FN double fence_edge_rate(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                                double y, double a, double b) {
  return exact_local_rate(exact_rates(o, x, y, a, b));
}

/* A bound on |g''| over [a, b] (the bracket test's second order). */
EXACT_FN double fence_edge_bend(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                                double y, double a, double b) {
  return exact_local_bend(exact_rates(o, x, y, a, b));
}

EXACT_FN int fence_edge_poly(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                             double y, double* c) {
  return exact_local_poly(o, x, y, 0, 0.0, c);
}

EXACT_NO_EDGE_NEXT(fence)
EXACT_NO_EDGE_SWEEP(fence)
EXACT_NO_EDGE_ROOT(fence)
EXACT_NO_HINT(fence)

EXACT_FN void fence_cover(EXACT_GLOBAL const ExactObject* o, ExactData data, const ExactHint* hint,
                          double x, double y, double t, ExactRgb* c) {
  const double s = exact_local_x(exact_frame(o, x, y, t)) * o->param[2]; /* 1 / period */
  if (exact_frac(s) < o->param[1]) *c = exact_object_color(o);
}
