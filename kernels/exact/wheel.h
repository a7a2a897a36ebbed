/* wheel (host/include/accumcl/objects/wheel.hpp) under exact integration.
 * Edge 0: |p - c|^2 with the levels hub^2, rim_inner^2 and radius^2. A
 * moving wheel then has, for each spoke k (along the angle + k / spokes), its
 * coordinate across the spoke (levels -w/2 and w/2) and along it (level 0).
 * A wheel at rest (turning only) has instead one edge, the point's angle
 * from the spokes in spoke periods, rho = (polar angle / 2 pi - angle) *
 * spokes, with the levels m +- asin(w / 2r) spokes / 2 pi where the point
 * enters and leaves a spoke at its fixed distance r. */

/* The direction of spoke k when the wheel's angle has cosine ca and sine
 * sa: the host's table of (cos, sin) of 2 pi k / spokes (data.points from
 * o->first), turned by that angle. */
EXACT_FN void wheel_spoke(EXACT_GLOBAL const ExactObject* o, ExactData data, int k, double ca,
                          double sa, double* c, double* s) {
  EXACT_GLOBAL const double* d = data.points + 2 * (o->first + k);
  *c = ca * d[0] - sa * d[1];
  *s = sa * d[0] + ca * d[1];
}

EXACT_FN int wheel_edge_count(EXACT_GLOBAL const ExactObject* o) {
  return exact_at_rest(o) ? 2 : 1 + 2 * o->spokes;
}

/* Half the angle a spoke covers at distance r, in spoke periods: asin(w/2r)
 * turns, or the spoke's whole outward half-plane (1/4 turn) when r <= w/2;
 * at most 1/2 (then the spokes cover the whole circle). */
EXACT_FN double wheel_half_angle(EXACT_GLOBAL const ExactObject* o, double r) {
  const double turns = r > o->param[1] ? asin(o->param[1] / r) / EXACT_TWO_PI : 0.25;
  return fmin(0.5, turns * o->spokes);
}

EXACT_FN ExactLevels wheel_edge_levels(EXACT_GLOBAL const ExactObject* o, int e, double x,
                                         double y) {
  if (e == 1 && exact_at_rest(o)) {
    const double dx = x - o->pos[0], dy = y - o->pos[1];
    const double h = wheel_half_angle(o, sqrt(dx * dx + dy * dy));
    ExactLevels L = exact_levels1(1.0, -h);
    L.offsets[1] = h;
    L.count = 2;
    return L;
  }
  ExactLevels L = exact_levels1(0.0, 0.0);
  if (e == 0) {
    L.offsets[0] = o->param[3] * o->param[3];
    L.offsets[1] = o->param[2] * o->param[2];
    L.offsets[2] = o->param[0] * o->param[0];
    L.count = 3;
  } else if ((e - 1) % 2 == 0) {
    L.offsets[0] = -o->param[1];
    L.offsets[1] = o->param[1];
    L.count = 2;
  }
  return L;
}

EXACT_FN double wheel_edge(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                           double y, double t) {
  const ExactFrame f = exact_frame(o, x, y, t);
  if (e == 0) return f.dx * f.dx + f.dy * f.dy;
  if (exact_at_rest(o)) return (atan2(f.dy, f.dx) / EXACT_TWO_PI - f.angle) * o->spokes;
  double cp, sp;
  wheel_spoke(o, data, (e - 1) / 2, f.ca, f.sa, &cp, &sp);
  return (e - 1) % 2 == 0 ? -f.dx * sp + f.dy * cp : f.dx * cp + f.dy * sp;
}

EXACT_FN double wheel_edge_rate(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                                double y, double a, double b) {
  const ExactRates r = exact_rates(o, x, y, a, b);
  if (e == 0) return 2.0 * r.dmax * r.speed;
  return exact_at_rest(o) ? o->spokes * r.turn : exact_local_rate(r);
}

/* A bound on |g''| over [a, b] (the bracket test's second order). */
EXACT_FN double wheel_edge_bend(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                                double y, double a, double b) {
  const ExactRates r = exact_rates(o, x, y, a, b);
  if (e == 0) return exact_distance2_bend(r);
  return exact_at_rest(o) ? o->spokes * r.spin : exact_local_bend(r);
}

EXACT_FN int wheel_edge_poly(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                             double y, double* c) {
  if (e == 0) return exact_distance2_poly(o, x, y, c);
  if (exact_at_rest(o)) {
    /* wheel_edge at t = 0, where the angle is o->angle: no cos, sin to turn by */
    c[0] = (atan2(y - o->pos[1], x - o->pos[0]) / EXACT_TWO_PI - o->angle) * o->spokes;
    c[1] = -o->omega * o->spokes;
    c[2] = -0.5 * o->alpha * o->spokes;
    return 1;
  }
  if (o->omega != 0.0 || o->alpha != 0.0) return 0;
  /* spoke k's frame is the wheel's turned by k / spokes: rotate the local axes */
  double cp, sp;
  wheel_spoke(o, data, (e - 1) / 2, o->cos0, o->sin0, &cp, &sp);
  if ((e - 1) % 2 == 0)
    exact_projection_poly(o, x, y, -sp, cp, 0.0, c);  /* across */
  else
    exact_projection_poly(o, x, y, cp, sp, 0.0, c);   /* along */
  return 1;
}

EXACT_NO_EDGE_NEXT(wheel)
EXACT_NO_EDGE_SWEEP(wheel)
EXACT_NO_EDGE_ROOT(wheel)

/* A wheel at rest (turning only) holds the point at one distance r and
 * polar angle theta: its hint is theta in turns, the half angle a spoke
 * covers at r (wheel_half_angle) and r, so that its cover at time t needs
 * only the wheel's angle then. */
EXACT_FN void wheel_hint(EXACT_GLOBAL const ExactObject* o, ExactData data, double x, double y,
                         ExactHint* hint) {
  if (!exact_at_rest(o)) return;
  const double dx = x - o->pos[0], dy = y - o->pos[1];
  hint->v[2] = sqrt(dx * dx + dy * dy);
  hint->v[0] = atan2(dy, dx) / EXACT_TWO_PI;
  hint->v[1] = wheel_half_angle(o, hint->v[2]);
}

EXACT_FN void wheel_cover(EXACT_GLOBAL const ExactObject* o, ExactData data, const ExactHint* hint,
                          double x, double y, double t, ExactRgb* c) {
  if (exact_at_rest(o)) {
    const double r = hint->v[2];
    if (r > o->param[0]) return;
    /* the point's angle from the nearest spoke, in spoke periods */
    const double rho = exact_frac((hint->v[0] - exact_angle(o, t)) * o->spokes);
    if (r >= o->param[2] || r <= o->param[3] || fmin(rho, 1.0 - rho) <= hint->v[1])
      *c = exact_object_color(o);
    return;
  }
  const ExactFrame f = exact_frame(o, x, y, t);
  const double r = sqrt(f.dx * f.dx + f.dy * f.dy);
  if (r > o->param[0]) return;
  int in = r >= o->param[2] || r <= o->param[3];
  /* the point in the wheel's frame, then against each spoke's direction there */
  const double lx = exact_local_x(f), ly = exact_local_y(f);
  EXACT_GLOBAL const double* d = data.points + 2 * o->first;
  for (int k = 0; k < o->spokes && !in; ++k) {
    const double along = lx * d[2 * k] + ly * d[2 * k + 1];
    const double across = ly * d[2 * k] - lx * d[2 * k + 1];
    in = along >= 0.0 && fabs(across) <= o->param[1];
  }
  if (in) *c = exact_object_color(o);
}
