/* Exact temporal integration, the part every object type shares. Written in
 * the subset of C that C++ (host/src/exact.cpp, the reference) and OpenCL C
 * with cl_khr_fp64 (kernels/exact.cl) both compile, with one arithmetic.
 *
 * At a fixed point the scene's colour is piecewise constant in time: it
 * changes only when an edge sweeps across the point. Each object type states
 * its edges as scalar functions g(t) of the point in its moving frame and the
 * levels at which its coverage can change (a lattice of levels for a fence's
 * slats, a sector's rays, an image's texel grid; single levels for a circle
 * or an edge's line). exact_next_crossing finds the first time after t at
 * which g crosses a level, to EXACT_EPS, never missing one beyond rounding:
 * it bisects the interval, keeps every piece whose ends lie on different
 * sides of a level, and discards one whose ends lie between the same two
 * levels only when a bound on |g'| or on |g''| over it (NAME_edge_rate,
 * NAME_edge_bend) proves that g stays between them.
 */
#ifndef ACCUMCL_EXACT_COMMON_H
#define ACCUMCL_EXACT_COMMON_H

/* In OpenCL every helper is inlined into the sweep of one sample (PoCL
 * otherwise calls each one, measured 20% slower for a fence), and that
 * sweep, exact_sample, is called: inlined into the kernel, its private
 * arrays were kept for every work-item of PoCL's work-group at once, which
 * overran the thread's stack. */
#ifdef __OPENCL_C_VERSION__
#define EXACT_FN inline __attribute__((always_inline))
#define EXACT_SWEEP_FN __attribute__((noinline))
#define EXACT_GLOBAL __global
#else
#define EXACT_FN static inline
#define EXACT_SWEEP_FN static
#define EXACT_GLOBAL
#endif

EXACT_FN int exact_mini(int a, int b) { return a < b ? a : b; }

/* s - floor(s), in [0, 1), through a conversion to a whole number: the same
 * value as floor's (s - trunc(s) is exact, and adding 1 to a negative one
 * rounds s - floor(s) once), in fewer steps. Beyond 2^52 every s is whole. */
EXACT_FN double exact_frac(double s) {
  if (!(fabs(s) < 4503599627370496.0)) return s - s;
  const double f = s - (double)(long)s;
  return f < 0.0 ? f + 1.0 : f;
}

#define EXACT_TWO_PI 6.283185307179586476925286766559
/* Width below which a bracket is not split again (frames). */
#define EXACT_EPS 1e-12
/* Deepest bracket stack: the window halved 64 times is far below EXACT_EPS. */
#define EXACT_STACK 64
#define EXACT_NONE 1e300

/* The object's angle at time t, turns. */
EXACT_FN double exact_angle(EXACT_GLOBAL const ExactObject* o, double t) {
  return o->angle + o->omega * t + 0.5 * o->alpha * t * t;
}

/* Where a point is relative to a moving object at time t. */
typedef struct ExactFrame {
  double dx, dy;  /* the point minus the object's position */
  double ca, sa;  /* cos and sin of the object's angle */
  double angle;   /* turns */
} ExactFrame;

EXACT_FN ExactFrame exact_frame(EXACT_GLOBAL const ExactObject* o, double x, double y, double t) {
  ExactFrame f;
  f.dx = x - (o->pos[0] + o->vel[0] * t + 0.5 * o->acc[0] * t * t);
  f.dy = y - (o->pos[1] + o->vel[1] * t + 0.5 * o->acc[1] * t * t);
  if (o->omega == 0.0 && o->alpha == 0.0) {
    f.angle = o->angle;
    f.ca = o->cos0;
    f.sa = o->sin0;
  } else {
    f.angle = exact_angle(o, t);
    f.ca = cos(EXACT_TWO_PI * f.angle);
    f.sa = sin(EXACT_TWO_PI * f.angle);
  }
  return f;
}

/* Bounds over [a, b] on how fast the point moves relative to the object. */
typedef struct ExactRates {
  double speed;  /* max |c'(t)|, px/frame */
  double turn;   /* max |angle'(t)|, turns/frame */
  double dmax;   /* max |p - c(t)| */
  double dmin;   /* min |p - c(t)| (a lower bound; 0 when it may vanish) */
  double acc;    /* |c''(t)|, px/frame^2 */
  double spin;   /* |angle''(t)|, turns/frame^2 */
} ExactRates;

EXACT_FN ExactRates exact_rates(EXACT_GLOBAL const ExactObject* o, double x, double y, double a,
                                double b) {
  ExactRates r;
  /* |v + acc t| and |omega + alpha t| are convex in t: their maxima are at the ends. */
  const double vax = o->vel[0] + o->acc[0] * a, vay = o->vel[1] + o->acc[1] * a;
  const double vbx = o->vel[0] + o->acc[0] * b, vby = o->vel[1] + o->acc[1] * b;
  r.speed = fmax(sqrt(vax * vax + vay * vay), sqrt(vbx * vbx + vby * vby));
  r.turn = fmax(fabs(o->omega + o->alpha * a), fabs(o->omega + o->alpha * b));
  const double dx = x - (o->pos[0] + o->vel[0] * a + 0.5 * o->acc[0] * a * a);
  const double dy = y - (o->pos[1] + o->vel[1] * a + 0.5 * o->acc[1] * a * a);
  const double d = sqrt(dx * dx + dy * dy);
  r.dmax = d + r.speed * (b - a);
  /* less a margin for the rounding of d and of the reach: where the
   * distance may vanish (a star's polar angle jumps there), dmin is 0 */
  const double reach = r.speed * (b - a);
  r.dmin = fmax(0.0, d - reach - 1e-12 * (d + reach));
  r.acc = sqrt(o->acc[0] * o->acc[0] + o->acc[1] * o->acc[1]);
  r.spin = fabs(o->alpha);
  return r;
}

/* |d/dt| of a coordinate of the point in the object's turning frame. */
EXACT_FN double exact_local_rate(ExactRates r) { return r.speed + EXACT_TWO_PI * r.turn * r.dmax; }

/* |d^2/dt^2| of that coordinate: the point is R(-theta) d(t), d = p - c(t),
 * whose second derivative is R(-theta) (d'' - 2 theta' J d' - theta'' J d -
 * theta'^2 d), J the quarter turn. */
EXACT_FN double exact_local_bend(ExactRates r) {
  const double w = EXACT_TWO_PI * r.turn;
  return r.acc + 2.0 * w * r.speed + (EXACT_TWO_PI * r.spin + w * w) * r.dmax;
}

/* |d^2/dt^2| of |p - c(t)|^2: 2 |d'|^2 + 2 d . d''. */
EXACT_FN double exact_distance2_bend(ExactRates r) {
  return 2.0 * r.speed * r.speed + 2.0 * r.dmax * r.acc;
}

/* The levels of an edge function: offsets[0..count) + m * period for every
 * integer m (period > 0), or just the offsets (period 0). wrap: where g
 * jumps by a whole number of periods that changes no coverage (a polar
 * angle at atan2's cut), the number of levels such a jump passes, else 0. */
typedef struct ExactLevels {
  double period;
  double offsets[4];
  int count;
  double wrap;
} ExactLevels;

/* Distance from g to the nearest level. */
EXACT_FN double exact_level_distance(double g, const ExactLevels* L) {
  double best = EXACT_NONE;
  for (int j = 0; j < L->count; ++j) {
    double d = g - L->offsets[j];
    if (L->period > 0.0) {
      d = d - L->period * floor(d / L->period);
      d = fmin(d, L->period - d);
    }
    best = fmin(best, fabs(d));
  }
  return best;
}

/* The number of levels below g (up to a constant): it steps by one at every level. */
EXACT_FN double exact_level_index(double g, const ExactLevels* L) {
  double n = 0.0;
  for (int j = 0; j < L->count; ++j) {
    if (L->period > 0.0)
      n += floor((g - L->offsets[j]) / L->period);
    else
      n += g >= L->offsets[j] ? 1.0 : 0.0;
  }
  return n;
}

/* Whether level indices ia and ib (exact_level_index) lie between the same
 * two levels, up to a jump of L->wrap levels. */
EXACT_FN int exact_same_side(double ia, double ib, const ExactLevels* L) {
  return ia == ib || (L->wrap > 0.0 && fmod(fabs(ia - ib), L->wrap) == 0.0);
}

/* An edge function: which one of a type's (`which`, its own numbering) and
 * its levels; the type's exact file evaluates it (exact_edge) and bounds its
 * rate (exact_edge_rate). */
typedef struct ExactEdge {
  int which;
  ExactLevels levels;
} ExactEdge;

/* Solver budget: bracket visits left for this sample (overflow: < 0). */
typedef struct ExactBudget {
  long visits;
  int overflow_object;
} ExactBudget;

/* The signed CDF of the temporal filter as a piecewise polynomial: piece k on
 * [knots[k], knots[k+1]], EXACT_CDF_DEGREE + 1 coefficients (lowest power
 * first) in t - knots[k]; 0 below the first knot, the end value above the
 * last. A piece of lower degree is padded with zeros above its own terms:
 * Horner then carries 0 exactly until the piece's leading coefficient, so
 * the value is the one of the piece's own degree, bit for bit, and one
 * unrolled evaluation serves every filter. */
#define EXACT_CDF_DEGREE 7
typedef struct ExactCdf {
  EXACT_GLOBAL const double* knots;
  EXACT_GLOBAL const double* coeffs;
  int pieces;
} ExactCdf;

EXACT_FN double exact_cdf_piece(const ExactCdf* F, int k, double x) {
  EXACT_GLOBAL const double* c = F->coeffs + k * (EXACT_CDF_DEGREE + 1);
  double v = c[7];
  v = v * x + c[6];
  v = v * x + c[5];
  v = v * x + c[4];
  v = v * x + c[3];
  v = v * x + c[2];
  v = v * x + c[1];
  return v * x + c[0];
}

EXACT_FN double exact_cdf(const ExactCdf* F, double t) {
  if (F->pieces < 1 || !(t >= F->knots[0])) return 0.0;
  if (t >= F->knots[F->pieces])
    return exact_cdf_piece(F, F->pieces - 1, F->knots[F->pieces] - F->knots[F->pieces - 1]);
  int lo = 0, hi = F->pieces - 1;
  while (lo < hi) {
    const int mid = (lo + hi + 1) / 2;
    if (F->knots[mid] <= t) lo = mid;
    else hi = mid - 1;
  }
  return exact_cdf_piece(F, lo, t - F->knots[lo]);
}

/* The same for times that only increase: *piece starts at 0 and moves
 * forward (the events of a sample come in order). */
EXACT_FN double exact_cdf_forward(const ExactCdf* F, double t, int* piece) {
  if (F->pieces < 1 || !(t >= F->knots[0])) return 0.0;
  if (t >= F->knots[F->pieces]) return exact_cdf(F, t);
  int k = *piece;
  while (k + 1 < F->pieces && F->knots[k + 1] <= t) ++k;
  *piece = k;
  return exact_cdf_piece(F, k, t - F->knots[k]);
}

typedef struct ExactRgb {
  double r, g, b;
} ExactRgb;

/* The data records point into: polygon vertices as (x, y) pairs, texels. */
typedef struct ExactData {
  EXACT_GLOBAL const double* points;
  EXACT_GLOBAL const float* texels;
} ExactData;

/* What an object's cover may work out once per sample and reuse at every
 * time of its window (v: NAME_hint's; types that need nothing leave it
 * unset), and whether the object stays beyond its reach of the sample over
 * the whole window (absent: then it covers the sample at no time, and its
 * edges and cover are not visited). */
typedef struct ExactHint {
  double v[3];
  int absent;
} ExactHint;

EXACT_FN ExactRgb exact_object_color(EXACT_GLOBAL const ExactObject* o) {
  ExactRgb c;
  c.r = o->color[0];
  c.g = o->color[1];
  c.b = o->color[2];
  return c;
}

/* The point in the object's turning frame: x along its angle. */
EXACT_FN double exact_local_x(ExactFrame f) { return f.dx * f.ca + f.dy * f.sa; }
EXACT_FN double exact_local_y(ExactFrame f) { return f.dy * f.ca - f.dx * f.sa; }

/* (p - c(t)) . (kx, ky) + shift as a quadratic in t: c[0] + c[1] t + c[2] t^2. */
EXACT_FN void exact_projection_poly(EXACT_GLOBAL const ExactObject* o, double x, double y,
                                    double kx, double ky, double shift, double* c) {
  c[0] = (kx * (x - o->pos[0]) + ky * (y - o->pos[1])) + shift;
  c[1] = -(kx * o->vel[0] + ky * o->vel[1]);
  c[2] = -0.5 * (kx * o->acc[0] + ky * o->acc[1]);
}

/* When the object does not turn, a coordinate of the point in its frame
 * (local x for axis 0, y for axis 1), plus `shift`, is such a quadratic. */
EXACT_FN int exact_local_poly(EXACT_GLOBAL const ExactObject* o, double x, double y, int axis,
                              double shift, double* c) {
  if (o->omega != 0.0 || o->alpha != 0.0) return 0;
  /* local x = dx ca + dy sa, local y = dy ca - dx sa */
  exact_projection_poly(o, x, y, axis == 0 ? o->cos0 : -o->sin0, axis == 0 ? o->sin0 : o->cos0,
                        shift, c);
  return 1;
}

/* The object's position does not change. */
EXACT_FN int exact_at_rest(EXACT_GLOBAL const ExactObject* o) {
  return o->vel[0] == 0.0 && o->vel[1] == 0.0 && o->acc[0] == 0.0 && o->acc[1] == 0.0;
}

/* |p - c(t)|^2 as a quadratic in t, when the object does not accelerate. */
EXACT_FN int exact_distance2_poly(EXACT_GLOBAL const ExactObject* o, double x, double y,
                                  double* c) {
  if (o->acc[0] != 0.0 || o->acc[1] != 0.0) return 0;
  const double dx = x - o->pos[0], dy = y - o->pos[1];
  c[0] = dx * dx + dy * dy;
  c[1] = -2.0 * (dx * o->vel[0] + dy * o->vel[1]);
  c[2] = o->vel[0] * o->vel[0] + o->vel[1] * o->vel[1];
  return 1;
}

/* The smallest root in (t0, t1] of c0 + c1 t + c2 t^2 = L, or EXACT_NONE. */
EXACT_FN double exact_quadratic_next(const double* c, double L, double t0, double t1) {
  const double a = c[2], b = c[1], k = c[0] - L;
  double r0 = EXACT_NONE, r1 = EXACT_NONE;
  if (a == 0.0) {
    if (b != 0.0) r0 = -k / b;
  } else {
    const double disc = b * b - 4.0 * a * k;
    if (disc < 0.0) return EXACT_NONE;
    const double q = -0.5 * (b + (b >= 0.0 ? sqrt(disc) : -sqrt(disc)));
    r0 = q / a;
    if (q != 0.0) r1 = k / q;
  }
  double best = EXACT_NONE;
  if (r0 > t0 && r0 <= t1) best = r0;
  if (r1 > t0 && r1 <= t1 && r1 < best) best = r1;
  return best;
}

EXACT_FN ExactLevels exact_levels1(double period, double offset) {
  ExactLevels L;
  L.period = period;
  L.offsets[0] = offset;
  L.count = 1;
  L.wrap = 0.0;
  return L;
}

/* The hooks a type may leave at their defaults (docs/architecture.md, "A
 * new object type"): a type writes the hooks it has and names the others
 * here, so that each default is written once. EXACT_NO_EDGE_NEXT: no closed
 * form for the next crossing beyond NAME_edge_poly's quadratic;
 * EXACT_NO_EDGE_SWEEP and EXACT_NO_EDGE_ROOT: no monotone sweep of its own
 * levels; EXACT_NO_HINT: a cover that works nothing out once per sample. */
#define EXACT_NO_EDGE_NEXT(name)                                                                      \
  EXACT_FN int name##_edge_next(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x, \
                                double y, double t0, double t1, double* next) {                     \
    return 0;                                                                                        \
  }
#define EXACT_NO_EDGE_SWEEP(name)                                                                      \
  EXACT_FN int name##_edge_sweep(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x, \
                                 double y, double t0, double* start) {                               \
    return 0;                                                                                         \
  }
#define EXACT_NO_EDGE_ROOT(name)                                                                          \
  EXACT_FN double name##_edge_root(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x, \
                                   double y, double level) {                                            \
    return EXACT_NONE;                                                                                   \
  }
#define EXACT_NO_HINT(name)                                                                        \
  EXACT_FN void name##_hint(EXACT_GLOBAL const ExactObject* o, ExactData data, double x, double y, \
                            ExactHint* hint) {}

#endif
