/* polygon (host/include/accumcl/objects/polygon.hpp) under exact integration.
 * Even-odd coverage changes only where the point, in the polygon's turning
 * frame, crosses an edge: edge e is the signed area cross(b - a, q - a) of
 * the e-th side, level 0 (the side's whole line, a superset). */
EXACT_FN int polygon_edge_count(EXACT_GLOBAL const ExactObject* o) { return o->count; }

EXACT_FN ExactLevels polygon_edge_levels(EXACT_GLOBAL const ExactObject* o, int e, double x,
                                         double y) {
  return exact_levels1(0.0, 0.0);
}

EXACT_FN double polygon_edge(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                             double y, double t) {
  const ExactFrame f = exact_frame(o, x, y, t);
  EXACT_GLOBAL const double* p = data.points + 2 * o->first;
  const int j = e == 0 ? o->count - 1 : e - 1;
  const double ax = p[2 * j], ay = p[2 * j + 1], bx = p[2 * e], by = p[2 * e + 1];
  return (bx - ax) * (exact_local_y(f) - ay) - (by - ay) * (exact_local_x(f) - ax);
}

EXACT_FN double polygon_edge_rate(EXACT_GLOBAL const ExactObject* o, ExactData data, int e,
                                  double x, double y, double a, double b) {
  EXACT_GLOBAL const double* p = data.points + 2 * o->first;
  const int j = e == 0 ? o->count - 1 : e - 1;
  const double ex = p[2 * e] - p[2 * j], ey = p[2 * e + 1] - p[2 * j + 1];
  return sqrt(ex * ex + ey * ey) * exact_local_rate(exact_rates(o, x, y, a, b));
}

/* A bound on |g''| over [a, b] (the bracket test's second order). */
EXACT_FN double polygon_edge_bend(EXACT_GLOBAL const ExactObject* o, ExactData data, int e,
                                  double x, double y, double a, double b) {
  EXACT_GLOBAL const double* p = data.points + 2 * o->first;
  const int j = e == 0 ? o->count - 1 : e - 1;
  const double ex = p[2 * e] - p[2 * j], ey = p[2 * e + 1] - p[2 * j + 1];
  return sqrt(ex * ex + ey * ey) * exact_local_bend(exact_rates(o, x, y, a, b));
}

EXACT_FN int polygon_edge_poly(EXACT_GLOBAL const ExactObject* o, ExactData data, int e,
                               double x, double y, double* c) {
  double lx[3], ly[3];
  if (!exact_local_poly(o, x, y, 0, 0.0, lx) || !exact_local_poly(o, x, y, 1, 0.0, ly))
    return 0;
  EXACT_GLOBAL const double* p = data.points + 2 * o->first;
  const int j = e == 0 ? o->count - 1 : e - 1;
  const double ax = p[2 * j], ay = p[2 * j + 1], ex = p[2 * e] - ax, ey = p[2 * e + 1] - ay;
  /* ex (ly - ay) - ey (lx - ax) */
  c[0] = ex * (ly[0] - ay) - ey * (lx[0] - ax);
  c[1] = ex * ly[1] - ey * lx[1];
  c[2] = ex * ly[2] - ey * lx[2];
  return 1;
}

EXACT_NO_EDGE_NEXT(polygon)
EXACT_NO_EDGE_SWEEP(polygon)
EXACT_NO_EDGE_ROOT(polygon)
EXACT_NO_HINT(polygon)

EXACT_FN void polygon_cover(EXACT_GLOBAL const ExactObject* o, ExactData data,
                            const ExactHint* hint, double x, double y, double t, ExactRgb* c) {
  const ExactFrame f = exact_frame(o, x, y, t);
  const double lx = exact_local_x(f), ly = exact_local_y(f);
  EXACT_GLOBAL const double* p = data.points + 2 * o->first;
  int inside = 0;
  for (int i = 0, j = o->count - 1; i < o->count; j = i++) {
    const double ax = p[2 * j], ay = p[2 * j + 1], bx = p[2 * i], by = p[2 * i + 1];
    if ((by > ly) != (ay > ly) && lx < bx + (ly - by) * (ax - bx) / (ay - by)) inside = !inside;
  }
  if (inside) *c = exact_object_color(o);
}
