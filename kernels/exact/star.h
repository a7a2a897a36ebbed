/* star (host/include/accumcl/objects/star.hpp) under exact integration.
 * Covered inside the radius where frac(u) < 1/2, u = (polar angle / 2 pi -
 * angle) * spokes: edge 0 is |p - c|^2 with the level radius^2, edge 1 is u
 * with the levels m / 2 (atan2's jump by `spokes` at its cut is a whole
 * number of periods, so it changes no coverage). */
EXACT_FN int star_edge_count(EXACT_GLOBAL const ExactObject* o) { return 2; }

/* cross(ray k, (dx, dy)) for the host's table of ray directions
 * (data.points from o->first): positive where the direction lies
 * counterclockwise of the ray, within half a turn. */
EXACT_FN double star_ray_side(EXACT_GLOBAL const ExactObject* o, ExactData data, int k, double dx,
                              double dy) {
  EXACT_GLOBAL const double* d = data.points + 2 * (o->first + k);
  return d[0] * dy - d[1] * dx;
}

/* The sector k in [0, 2 spokes) of a star that does not turn that holds the
 * direction (dx, dy) from its centre: between its rays k and k + 1
 * (counterclockwise, ray k at polar angle 2 pi angle + k pi / spokes, from
 * the host's table at data.points + 2 o->first), found by the sign of the
 * direction's cross product with the rays: first which half turn from ray 0,
 * then by halving, every ray of a half within half a turn of the direction.
 * Covered sectors are the even ones (frac(u) < 1/2). */
EXACT_FN int star_sector(EXACT_GLOBAL const ExactObject* o, ExactData data, double dx, double dy) {
  int lo = 0, hi = o->spokes;
  if (!(star_ray_side(o, data, 0, dx, dy) >= 0.0)) lo = o->spokes, hi = 2 * o->spokes;
  while (hi - lo > 1) {
    const int mid = (lo + hi) / 2;
    if (star_ray_side(o, data, mid, dx, dy) >= 0.0)
      lo = mid;
    else
      hi = mid;
  }
  return lo;
}

EXACT_FN ExactLevels star_edge_levels(EXACT_GLOBAL const ExactObject* o, int e, double x,
                                         double y) {
  if (e == 0) return exact_levels1(0.0, o->param[0] * o->param[0]);
  ExactLevels L = exact_levels1(0.5, 0.0);
  L.wrap = 2.0 * o->spokes; /* u jumps by `spokes` at atan2's cut */
  return L;
}

EXACT_FN double star_edge(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                          double y, double t) {
  const ExactFrame f = exact_frame(o, x, y, t);
  if (e == 0) return f.dx * f.dx + f.dy * f.dy;
  return (atan2(f.dy, f.dx) / EXACT_TWO_PI - f.angle) * o->spokes;
}

/* Bounds over [a, b] on |cross(d, d')| (*c) and on its rate (*c1), d = p -
 * c(t): cross(d, d') = -cross(d0, v) - t cross(d0, acc) + t^2 cross(v, acc) / 2,
 * d0 = p - c(0), a quadratic (the polar angle turns at cross(d, d') / |d|^2;
 * 0 for a point the centre moves straight at or away from), with a margin
 * for its rounding. */
EXACT_FN void star_cross_bounds(EXACT_GLOBAL const ExactObject* o, double x, double y, double a,
                                double b, double* c, double* c1) {
  const double dx = x - o->pos[0], dy = y - o->pos[1];
  const double k0 = -(dx * o->vel[1] - dy * o->vel[0]);
  const double k1 = -(dx * o->acc[1] - dy * o->acc[0]);
  const double k2 = 0.5 * (o->vel[0] * o->acc[1] - o->vel[1] * o->acc[0]);
  const double T = fmax(fabs(a), fabs(b));
  const double size = (fabs(dx) + fabs(dy)) * (fabs(o->vel[0]) + fabs(o->vel[1]) +
                                               T * (fabs(o->acc[0]) + fabs(o->acc[1]))) +
                      T * T * (fabs(o->vel[0]) + fabs(o->vel[1])) * (fabs(o->acc[0]) + fabs(o->acc[1]));
  double m = fmax(fabs(k0 + a * (k1 + a * k2)), fabs(k0 + b * (k1 + b * k2)));
  if (k2 != 0.0) {
    const double tv = -k1 / (2.0 * k2);
    if (tv > a && tv < b) m = fmax(m, fabs(k0 + tv * (k1 + tv * k2)));
  }
  *c = m + 1e-14 * size;
  *c1 = fmax(fabs(k1 + 2.0 * a * k2), fabs(k1 + 2.0 * b * k2)) + 1e-14 * size / fmax(T, 1.0);
}

EXACT_FN double star_edge_rate(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                               double y, double a, double b) {
  const ExactRates r = exact_rates(o, x, y, a, b);
  if (e == 0) return 2.0 * r.dmax * r.speed;
  /* d(atan2)/dt = cross(d, d') / |d|^2 <= min(|c'| / |d|, its cross's bound
   * / |d|^2): 0 for a star at rest, unbounded where a moving centre may pass. */
  if (r.speed == 0.0) return o->spokes * r.turn;
  if (!(r.dmin > 0.0)) return EXACT_NONE;
  double c, c1;
  star_cross_bounds(o, x, y, a, b, &c, &c1);
  const double w = fmin(r.speed / r.dmin, c / (r.dmin * r.dmin));
  return o->spokes * (w / EXACT_TWO_PI + r.turn);
}

/* A bound on |g''| over [a, b] (the bracket test's second order). */
EXACT_FN double star_edge_bend(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                               double y, double a, double b) {
  const ExactRates r = exact_rates(o, x, y, a, b);
  if (e == 0) return exact_distance2_bend(r);
  /* u = spokes (theta / 2 pi - angle), theta the polar angle of d = p - c:
   * theta'' = cross(d, d'')/|d|^2 - 2 (d . d') cross(d, d')/|d|^4, also
   * = cross(d, d')' / |d|^2 - 2 (d . d') cross(d, d') / |d|^4 */
  if (r.speed == 0.0 && r.acc == 0.0) return o->spokes * r.spin;
  if (!(r.dmin > 0.0)) return EXACT_NONE;
  double c, c1;
  star_cross_bounds(o, x, y, a, b, &c, &c1);
  const double d2 = r.dmin * r.dmin;
  const double bend = fmin(r.acc / r.dmin + 2.0 * r.speed * r.speed / d2,
                           c1 / d2 + 2.0 * r.dmax * r.speed * c / (d2 * d2));
  return o->spokes * (bend / EXACT_TWO_PI + r.spin);
}

EXACT_FN int star_edge_poly(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                            double y, double* c) {
  if (e == 0) return exact_distance2_poly(o, x, y, c);
  /* At rest but turning, the polar angle is constant: u is the angle's quadratic. */
  if (!exact_at_rest(o)) return 0;
  c[0] = star_edge(o, data, 1, x, y, 0.0);
  c[1] = -o->omega * o->spokes;
  c[2] = -0.5 * o->alpha * o->spokes;
  return 1;
}

/* The first time in (t0, t1] at which the centre of a star that moves
 * without turning passes through the point (d(t) = p - c(t) vanishes, to
 * `near`), where the polar angle jumps, or EXACT_NONE. */
EXACT_FN double star_centre_pass(EXACT_GLOBAL const ExactObject* o, double dx, double dy,
                                 double t0, double t1, double near) {
  /* each coordinate of d is c[0] + c[1] t + c[2] t^2; the roots of one that
   * moves, checked on the other */
  const int k = o->vel[0] != 0.0 || o->acc[0] != 0.0 ? 0 : 1;
  double c[3];
  c[0] = k == 0 ? dx : dy;
  c[1] = -o->vel[k];
  c[2] = -0.5 * o->acc[k];
  if (c[1] == 0.0 && c[2] == 0.0) return EXACT_NONE; /* at rest */
  double from = t0;
  for (int root = 0; root < 2; ++root) {
    const double r = exact_quadratic_next(c, 0.0, from, t1);
    if (r >= EXACT_NONE) break;
    const double other = (k == 0 ? dy : dx) - o->vel[1 - k] * r - 0.5 * o->acc[1 - k] * r * r;
    if (fabs(other) <= near) return r;
    from = r;
  }
  return EXACT_NONE;
}

/* A star that moves without turning: u crosses the level j/2 where the point
 * crosses the ray at polar angle 2 pi (angle + j / (2 spokes)), a root of the
 * quadratic cross(ray, p - c(t)) with the point on the ray's side, and it
 * jumps where the centre passes through the point. The first level reached
 * is next to u just after t0 (two on each side, as exact_poly_next): u(t0),
 * or at t0 on the centre the direction the point leaves it in, -c'(t0) (or
 * -c'' where c' vanishes too). */
EXACT_FN int star_edge_next(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                            double y, double t0, double t1, double* next) {
  if (e != 1 || o->omega != 0.0 || o->alpha != 0.0 || exact_at_rest(o)) return 0;
  const double dx = x - o->pos[0], dy = y - o->pos[1];
  const double near = 1e-12 * (1.0 + fabs(dx) + fabs(dy));
  double wx = dx - o->vel[0] * t0 - 0.5 * o->acc[0] * t0 * t0;
  double wy = dy - o->vel[1] * t0 - 0.5 * o->acc[1] * t0 * t0;
  if (fabs(wx) + fabs(wy) <= near) {
    wx = -(o->vel[0] + o->acc[0] * t0), wy = -(o->vel[1] + o->acc[1] * t0);
    if (fabs(wx) + fabs(wy) <= 1e-12 * (fabs(o->vel[0]) + fabs(o->vel[1])))
      wx = -o->acc[0], wy = -o->acc[1];
  }
  const double j0 = floor(2.0 * (atan2(wy, wx) / EXACT_TWO_PI - o->angle) * o->spokes);
  double best = star_centre_pass(o, dx, dy, t0, t1, near);
  for (int m = -1; m <= 2; ++m) {
    const double phi = EXACT_TWO_PI * (o->angle + (j0 + m) / (2.0 * o->spokes));
    const double cp = cos(phi), sp = sin(phi);
    /* the point's side of the ray's line, sp dx(t) - cp dy(t) */
    double c[3];
    exact_projection_poly(o, x, y, sp, -cp, 0.0, c);
    double from = t0;
    for (int root = 0; root < 2; ++root) {
      const double r = exact_quadratic_next(c, 0.0, from, fmin(t1, best));
      if (r >= EXACT_NONE) break;
      const double ax = dx - o->vel[0] * r - 0.5 * o->acc[0] * r * r;
      const double ay = dy - o->vel[1] * r - 0.5 * o->acc[1] * r * r;
      if (cp * ax + sp * ay > 0.0) {
        best = fmin(best, r);
        break;
      }
      from = r;  /* the opposite ray: try the quadratic's other root */
    }
  }
  *next = best;
  return 1;
}

/* A star that moves at constant velocity without turning sweeps edge 1
 * itself: seen from the point, its centre moves along a line, so the polar
 * angle of p - c(t) turns one way only (the sign of cross(p - c, v), the
 * same at every t) and u meets its levels in order. Level m / 2 is the ray
 * at polar angle 2 pi angle + m pi / spokes, whose direction the host
 * tabulated (data.points from o->first, m mod 2 spokes): the point crosses
 * that ray's line once, at a root of a linear function, and reaches the ray
 * only if the centre is then behind it. Returns the direction of u (1 up,
 * -1 down) or 0 (the closed form, star_edge_next, serves the others, and a
 * point on the centre's line of motion, whose angle jumps as it passes). */
EXACT_FN int star_edge_sweep(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                             double y, double t0, double* start) {
  if (e != 1 || o->omega != 0.0 || o->alpha != 0.0 || exact_at_rest(o) || o->acc[0] != 0.0 ||
      o->acc[1] != 0.0)
    return 0;
  /* d theta / dt has the sign of cross(w, -v), w = p - c(t); the v t terms cancel. */
  const double turn = (y - o->pos[1]) * o->vel[0] - (x - o->pos[0]) * o->vel[1];
  if (turn == 0.0) return 0;
  /* u(t0) lies between the levels k / 2 and (k + 1) / 2 of its sector k */
  const double dx = x - (o->pos[0] + o->vel[0] * t0), dy = y - (o->pos[1] + o->vel[1] * t0);
  *start = 0.5 * (star_sector(o, data, dx, dy) + 0.5);
  return turn > 0.0 ? 1 : -1;
}

EXACT_FN double star_edge_root(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                               double y, double level) {
  const double rays = 2.0 * o->spokes;
  const double m = 2.0 * level; /* a whole number: the levels are the multiples of 1/2 */
  const int k = (int)(m - rays * floor(m / rays));
  EXACT_GLOBAL const double* d = data.points + 2 * (o->first + k);
  const double dx = x - o->pos[0], dy = y - o->pos[1];
  /* the point's side of the ray's line, d.y dx(t) - d.x dy(t), linear in t */
  const double c0 = -star_ray_side(o, data, k, dx, dy), c1 = d[0] * o->vel[1] - d[1] * o->vel[0];
  if (c1 == 0.0) return EXACT_NONE;
  const double r = -c0 / c1;
  return d[0] * (dx - o->vel[0] * r) + d[1] * (dy - o->vel[1] * r) > 0.0 ? r : EXACT_NONE;
}

EXACT_FN void star_hint(EXACT_GLOBAL const ExactObject* o, ExactData data, double x, double y,
                        ExactHint* hint) {} /* its cover needs none */

EXACT_FN void star_cover(EXACT_GLOBAL const ExactObject* o, ExactData data, const ExactHint* hint,
                         double x, double y, double t, ExactRgb* c) {
  const ExactFrame f = exact_frame(o, x, y, t);
  if (f.dx * f.dx + f.dy * f.dy > o->param[0] * o->param[0]) return;
  if (o->omega == 0.0 && o->alpha == 0.0) {
    /* by the table, unless the point lies within rounding of a ray, where
     * the polar angle decides as the reference renderer's test does */
    const int k = star_sector(o, data, f.dx, f.dy);
    const int k1 = k + 1 < 2 * o->spokes ? k + 1 : 0;
    const double near = 1e-9 * (fabs(f.dx) + fabs(f.dy));
    if (fabs(star_ray_side(o, data, k, f.dx, f.dy)) > near &&
        fabs(star_ray_side(o, data, k1, f.dx, f.dy)) > near) {
      if (k % 2 == 0) *c = exact_object_color(o);
      return;
    }
  }
  const double u = (atan2(f.dy, f.dx) / EXACT_TWO_PI - f.angle) * o->spokes;
  if (exact_frac(u) < 0.5) *c = exact_object_color(o);
}
