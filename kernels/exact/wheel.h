/* wheel (host/include/accumcl/objects/wheel.hpp) under exact integration.
 * Edge 0: |p - c|^2 with the levels hub^2, rim_inner^2 and radius^2; then for
 * each spoke k (along the angle + k / spokes) its coordinate across the spoke
 * (levels -w/2 and w/2) and along it (level 0). */
EXACT_FN int wheel_edge_count(EXACT_GLOBAL const ExactObject* o) { return 1 + 2 * o->spokes; }

EXACT_FN ExactLevels wheel_edge_levels(EXACT_GLOBAL const ExactObject* o, int e) {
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
  const int k = (e - 1) / 2;
  const double phi = EXACT_TWO_PI * (f.angle + (double)k / o->spokes);
  const double cp = cos(phi), sp = sin(phi);
  return (e - 1) % 2 == 0 ? -f.dx * sp + f.dy * cp : f.dx * cp + f.dy * sp;
}

EXACT_FN double wheel_edge_rate(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                                double y, double a, double b) {
  const ExactRates r = exact_rates(o, x, y, a, b);
  return e == 0 ? 2.0 * r.dmax * r.speed : exact_local_rate(r);
}

EXACT_FN int wheel_edge_poly(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                             double y, double* c) {
  if (e == 0) return exact_distance2_poly(o, x, y, c);
  if (o->omega != 0.0 || o->alpha != 0.0) return 0;
  /* spoke k's frame is the wheel's turned by k / spokes: rotate the local axes */
  const int k = (e - 1) / 2;
  const double phi = EXACT_TWO_PI * (o->angle + (double)k / o->spokes);
  const double cp = cos(phi), sp = sin(phi);
  const double kx = (e - 1) % 2 == 0 ? -sp : cp, ky = (e - 1) % 2 == 0 ? cp : sp;
  c[0] = kx * (x - o->pos[0]) + ky * (y - o->pos[1]);
  c[1] = -(kx * o->vel[0] + ky * o->vel[1]);
  c[2] = -0.5 * (kx * o->acc[0] + ky * o->acc[1]);
  return 1;
}

EXACT_FN void wheel_cover(EXACT_GLOBAL const ExactObject* o, ExactData data, double x, double y,
                          double t, ExactRgb* c) {
  const ExactFrame f = exact_frame(o, x, y, t);
  const double r = sqrt(f.dx * f.dx + f.dy * f.dy);
  if (r > o->param[0]) return;
  int in = r >= o->param[2] || r <= o->param[3];
  for (int k = 0; k < o->spokes && !in; ++k) {
    const double phi = EXACT_TWO_PI * (f.angle + (double)k / o->spokes);
    const double along = f.dx * cos(phi) + f.dy * sin(phi);
    const double across = -f.dx * sin(phi) + f.dy * cos(phi);
    in = along >= 0.0 && fabs(across) <= o->param[1];
  }
  if (in) *c = exact_object_color(o);
}
