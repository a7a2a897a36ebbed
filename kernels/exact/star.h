/* star (host/include/accumcl/objects/star.hpp) under exact integration.
 * Covered inside the radius where frac(u) < 1/2, u = (polar angle / 2 pi -
 * angle) * spokes: edge 0 is |p - c|^2 with the level radius^2, edge 1 is u
 * with the levels m / 2 (atan2's jump by `spokes` at its cut is a whole
 * number of periods, so it changes no coverage). */
EXACT_FN int star_edge_count(EXACT_GLOBAL const ExactObject* o) { return 2; }

EXACT_FN ExactLevels star_edge_levels(EXACT_GLOBAL const ExactObject* o, int e) {
  return e == 0 ? exact_levels1(0.0, o->param[0] * o->param[0]) : exact_levels1(0.5, 0.0);
}

EXACT_FN double star_edge(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                          double y, double t) {
  const ExactFrame f = exact_frame(o, x, y, t);
  if (e == 0) return f.dx * f.dx + f.dy * f.dy;
  return (atan2(f.dy, f.dx) / EXACT_TWO_PI - f.angle) * o->spokes;
}

EXACT_FN double star_edge_rate(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                               double y, double a, double b) {
  const ExactRates r = exact_rates(o, x, y, a, b);
  if (e == 0) return 2.0 * r.dmax * r.speed;
  /* d(atan2)/dt <= |c'| / |p - c|: 0 for a star at rest, unbounded where a
   * moving centre may pass. */
  if (r.speed == 0.0) return o->spokes * r.turn;
  if (!(r.dmin > 0.0)) return EXACT_NONE;
  return o->spokes * (r.speed / (EXACT_TWO_PI * r.dmin) + r.turn);
}

EXACT_FN int star_edge_poly(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                            double y, double* c) {
  return e == 0 ? exact_distance2_poly(o, x, y, c) : 0;
}

EXACT_FN void star_cover(EXACT_GLOBAL const ExactObject* o, ExactData data, double x, double y,
                         double t, ExactRgb* c) {
  const ExactFrame f = exact_frame(o, x, y, t);
  if (sqrt(f.dx * f.dx + f.dy * f.dy) > o->param[0]) return;
  const double u = (atan2(f.dy, f.dx) / EXACT_TWO_PI - f.angle) * o->spokes;
  if (u - floor(u) < 0.5) *c = exact_object_color(o);
}
