/* Exact temporal integration of one spatial sample (after exact_common.h and
 * every kernels/exact/NAME.h): the dispatch to each type's edges, the
 * crossing search, and the sum over the segments between events,
 *   I = sum_j L_j (F(b_j - centre) - F(a_j - centre)),
 * L_j the scene's colour at the segment's midpoint (objects painted in order
 * over the background), F the filter's signed CDF. C++ and OpenCL C. */
#ifndef ACCUMCL_EXACT_SAMPLE_H
#define ACCUMCL_EXACT_SAMPLE_H

EXACT_FN int exact_edge_count(EXACT_GLOBAL const ExactObject* o) {
  switch (o->type) {
#define EXACT_CASE(id, name, ...) \
  case id:                   \
    return name##_edge_count(o);
    ACCUMCL_OBJECT_TYPES(EXACT_CASE)
#undef EXACT_CASE
  }
  return 0;
}

EXACT_FN ExactLevels exact_edge_levels(EXACT_GLOBAL const ExactObject* o, int e, double x,
                                       double y) {
  switch (o->type) {
#define EXACT_CASE(id, name, ...) \
  case id:                   \
    return name##_edge_levels(o, e, x, y);
    ACCUMCL_OBJECT_TYPES(EXACT_CASE)
#undef EXACT_CASE
  }
  return exact_levels1(0.0, 0.0);
}

EXACT_FN double exact_edge(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                           double y, double t) {
  switch (o->type) {
#define EXACT_CASE(id, name, ...) \
  case id:                   \
    return name##_edge(o, data, e, x, y, t);
    ACCUMCL_OBJECT_TYPES(EXACT_CASE)
#undef EXACT_CASE
  }
  return 0.0;
}

EXACT_FN double exact_edge_rate(EXACT_GLOBAL const ExactObject* o, ExactData data, int e,
                                double x, double y, double a, double b) {
  switch (o->type) {
#define EXACT_CASE(id, name, ...) \
  case id:                   \
    return name##_edge_rate(o, data, e, x, y, a, b);
    ACCUMCL_OBJECT_TYPES(EXACT_CASE)
#undef EXACT_CASE
  }
  return 0.0;
}

EXACT_FN double exact_edge_bend(EXACT_GLOBAL const ExactObject* o, ExactData data, int e,
                                double x, double y, double a, double b) {
  switch (o->type) {
#define EXACT_CASE(id, name, ...) \
  case id:                   \
    return name##_edge_bend(o, data, e, x, y, a, b);
    ACCUMCL_OBJECT_TYPES(EXACT_CASE)
#undef EXACT_CASE
  }
  return EXACT_NONE;
}

EXACT_FN int exact_edge_poly(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                            double y, double* c) {
  switch (o->type) {
#define EXACT_CASE(id, name, ...) \
  case id:                   \
    return name##_edge_poly(o, data, e, x, y, c);
    ACCUMCL_OBJECT_TYPES(EXACT_CASE)
#undef EXACT_CASE
  }
  return 0;
}

/* The two smallest levels >= x (up) or the two largest <= x (down). */
EXACT_FN void exact_two_levels(double x, const ExactLevels* L, int up, double* l1, double* l2) {
  double a = up ? EXACT_NONE : -EXACT_NONE, b = a;
  for (int j = 0; j < L->count; ++j) {
    double cand[2];
    int n = 1;
    if (L->period > 0.0) {
      const double k = up ? ceil((x - L->offsets[j]) / L->period)
                          : floor((x - L->offsets[j]) / L->period);
      cand[0] = L->offsets[j] + L->period * k;
      cand[1] = L->offsets[j] + L->period * (up ? k + 1.0 : k - 1.0);
      n = 2;
    } else {
      cand[0] = L->offsets[j];
      if (up ? cand[0] < x : cand[0] > x) continue;
    }
    for (int q = 0; q < n; ++q) {
      const double v = cand[q];
      /* Levels that coincide (to rounding) count once, so that the second is
       * really the next one. */
      const double same = 1e-12 * (1.0 + fabs(v));
      if (fabs(v - a) <= same || fabs(v - b) <= same) continue;
      if (up ? v < a : v > a) b = a, a = v;
      else if (up ? v < b : v > b) b = v;
    }
  }
  *l1 = a;
  *l2 = b;
}

/* The first crossing in (t0, t1] of an edge that is a quadratic in t. On
 * each side of its vertex g is monotone, so the first level it reaches there
 * is the next one in its direction; t0 is usually the time g crossed a level
 * and g(t0) may lie on either side of it by rounding, hence the margin and
 * the second level. */
EXACT_FN double exact_poly_next(const double* c, const ExactLevels* L, double t0, double t1) {
  const double slope = c[1] + 2.0 * c[2] * t0;
  if (slope == 0.0 && c[2] == 0.0) return EXACT_NONE; /* constant */
  int up = slope > 0.0 || (slope == 0.0 && c[2] > 0.0);
  const double tv = c[2] != 0.0 ? -c[1] / (2.0 * c[2]) : EXACT_NONE;
  const int turns = tv > t0 && tv < t1;
  const double end = turns ? tv : t1;
  double g = c[0] + t0 * (c[1] + t0 * c[2]);
  double l1, l2;
  exact_two_levels(up ? g - 1e-12 * (1.0 + fabs(g)) : g + 1e-12 * (1.0 + fabs(g)), L, up, &l1, &l2);
  double best = fmin(exact_quadratic_next(c, l1, t0, end), exact_quadratic_next(c, l2, t0, end));
  if (best < EXACT_NONE || !turns) return best;
  /* Past the vertex g runs back from its extreme g(tv). */
  up = !up;
  g = c[0] + tv * (c[1] + tv * c[2]);
  exact_two_levels(up ? g - 1e-12 * (1.0 + fabs(g)) : g + 1e-12 * (1.0 + fabs(g)), L, up, &l1, &l2);
  return fmin(exact_quadratic_next(c, l1, tv, t1), exact_quadratic_next(c, l2, tv, t1));
}

/* A type's closed form for the next crossing of edge e, where it has one
 * beyond a quadratic edge (returns 1 and sets *next). */
EXACT_FN int exact_edge_next(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                             double y, double t0, double t1, double* next) {
  switch (o->type) {
#define EXACT_CASE(id, name, ...) \
  case id:                   \
    return name##_edge_next(o, data, e, x, y, t0, t1, next);
    ACCUMCL_OBJECT_TYPES(EXACT_CASE)
#undef EXACT_CASE
  }
  return 0;
}

/* Whether the type sweeps edge e itself (its direction, 1 or -1, or 0, and
 * in *start g(t0) or any value between the same two levels), and the time
 * its sweep reaches a level. */
EXACT_FN int exact_edge_sweep(EXACT_GLOBAL const ExactObject* o, ExactData data, int e, double x,
                              double y, double t0, double* start) {
  switch (o->type) {
#define EXACT_CASE(id, name, ...) \
  case id:                   \
    return name##_edge_sweep(o, data, e, x, y, t0, start);
    ACCUMCL_OBJECT_TYPES(EXACT_CASE)
#undef EXACT_CASE
  }
  return 0;
}

EXACT_FN double exact_edge_root(EXACT_GLOBAL const ExactObject* o, ExactData data, int e,
                                double x, double y, double level) {
  switch (o->type) {
#define EXACT_CASE(id, name, ...) \
  case id:                   \
    return name##_edge_root(o, data, e, x, y, level);
    ACCUMCL_OBJECT_TYPES(EXACT_CASE)
#undef EXACT_CASE
  }
  return EXACT_NONE;
}

EXACT_FN void exact_hint(EXACT_GLOBAL const ExactObject* o, ExactData data, double x, double y,
                         ExactHint* h) {
  switch (o->type) {
#define EXACT_CASE(id, name, ...)        \
  case id:                               \
    name##_hint(o, data, x, y, h);       \
    break;
    ACCUMCL_OBJECT_TYPES(EXACT_CASE)
#undef EXACT_CASE
  }
}

EXACT_FN void exact_cover(EXACT_GLOBAL const ExactObject* o, ExactData data, const ExactHint* h,
                          double x, double y, double t, ExactRgb* c) {
  switch (o->type) {
#define EXACT_CASE(id, name, ...)          \
  case id:                                 \
    name##_cover(o, data, h, x, y, t, c);  \
    break;
    ACCUMCL_OBJECT_TYPES(EXACT_CASE)
#undef EXACT_CASE
  }
}

/* The first time in (t0, t1] at which edge e of object o crosses one of its
 * levels (to EXACT_EPS: the end of the bracket in which the level count
 * changes), or EXACT_NONE. A bracket [a, b] whose ends lie between
 * different levels (exact_same_side) holds a crossing and is always split. One whose ends lie
 * between the same two levels is dropped when g provably stays between
 * them, by either of two bounds over [a, b]: D on |g'| (the distances da,
 * db of g(a) and g(b) to the nearest level add up to more than D (b - a),
 * so g cannot reach a level and come back), or M on |g''| (g lies within
 * M (b - a)^2 / 8 of its chord, and min(da, db) exceeds that: this one also
 * drops the brackets beside a tangency, where g nears a level slowly, which
 * the first would split down to EXACT_EPS). Each test allows a margin of
 * rounding, 1e-13 (1 + |g|), the first against the drop and the second for
 * it; so the search misses no crossing but one whose excursion beyond the
 * level is within g's own rounding and that margin. Visits count against
 * the budget; past it the search stops and reports EXACT_NONE. */
EXACT_FN double exact_next_crossing(EXACT_GLOBAL const ExactObject* o, ExactData data, int e,
                                    double x, double y, double t0, double t1,
                                    ExactBudget* budget) {
  const ExactLevels L = exact_edge_levels(o, e, x, y);
  double poly[3], closed;
  if (exact_edge_next(o, data, e, x, y, t0, t1, &closed)) {
    --budget->visits;
    return closed;
  }
  if (exact_edge_poly(o, data, e, x, y, poly)) {
    --budget->visits;
    return exact_poly_next(poly, &L, t0, t1);
  }
  double sa[EXACT_STACK], sb[EXACT_STACK], sga[EXACT_STACK], sgb[EXACT_STACK];
  int top = 0;
  sa[0] = t0;
  sb[0] = t1;
  sga[0] = exact_edge(o, data, e, x, y, t0);
  sgb[0] = exact_edge(o, data, e, x, y, t1);
  top = 1;
  while (top > 0) {
    --top;
    const double a = sa[top], b = sb[top], ga = sga[top], gb = sgb[top];
    if (--budget->visits < 0) return EXACT_NONE;
    const int same = exact_same_side(exact_level_index(ga, &L), exact_level_index(gb, &L), &L);
    if (same) {
      const double D = exact_edge_rate(o, data, e, x, y, a, b);
      if (D == 0.0) continue; /* g is constant on [a, b]: it crosses nothing */
      const double da = exact_level_distance(ga, &L), db = exact_level_distance(gb, &L);
      /* The margin covers the rounding of g itself (a few ulps of its size). */
      const double margin = 1e-13 * (1.0 + fabs(ga) + fabs(gb));
      if (da + db > D * (b - a) + margin) continue;
      const double w = b - a, M = exact_edge_bend(o, data, e, x, y, a, b);
      if (fmin(da, db) + margin > 0.125 * M * w * w) continue;
    }
    const double m = 0.5 * (a + b);
    if (b - a <= EXACT_EPS || top + 2 > EXACT_STACK || !(m > a && m < b)) {
      if (!same) return b;
      continue;
    }
    const double gm = exact_edge(o, data, e, x, y, m);
    /* Right half first on the stack, so that the left half is searched first. */
    sa[top] = m, sb[top] = b, sga[top] = gm, sgb[top] = gb, ++top;
    sa[top] = a, sb[top] = m, sga[top] = ga, sgb[top] = gm, ++top;
  }
  return EXACT_NONE;
}

/* The sweep of an edge that is a quadratic in t (exact_edge_poly) or that
 * its type sweeps itself (exact_edge_sweep: monotone over the window, the
 * roots its own), used for every such edge while a sample's edges fit the
 * cache. On each side of its vertex g is monotone, so it meets its levels
 * there one after another, in order: after crossing level n the next
 * crossing is level n + 1 going up (n - 1 going down), and past the vertex g
 * runs back from the level it did not reach to the last one it crossed. The
 * state keeps that index, so an event costs one root instead of a search
 * for the nearest levels. Which of two levels comes first is decided by
 * where their roots lie, never by g at a crossing time (which rounding may
 * put on either side of the level just crossed). */
typedef struct ExactStep {
  double c[3];     /* g(t) = c[0] + c[1] t + c[2] t^2 */
  double inv_b;    /* 1 / c[1], for the root of a linear g */
  double end;      /* where the current monotone piece ends: the vertex or t1 */
  double t1;       /* the window's end */
  double period;   /* levels lv[j] + q period for every integer q, or (0) just lv[] */
  double lv[4];    /* the distinct levels, ascending (of one period: reduced into [0, period)) */
  double q;        /* the next level: lv[j] + q period (q = 0 without a period) */
  int j;           /* its index in lv; -1 or count: beyond the last level of a non-periodic set */
  int count;
  int up;          /* g increases on the current piece */
  int right;       /* the current piece lies right of the vertex (or g is linear) */
  int turns;       /* another piece follows this one, from the vertex to t1 */
  int own;         /* the type gives the roots (exact_edge_root), not the quadratic c */
} ExactStep;

/* The next level in the direction of S->up (dir 1) or back against it (-1). */
EXACT_FN void exact_step_move(ExactStep* S, int dir) {
  S->j += S->up ? dir : -dir;
  if (S->period > 0.0) {
    if (S->j >= S->count) S->j = 0, S->q += 1.0;
    else if (S->j < 0) S->j = S->count - 1, S->q -= 1.0;
  }
}

/* Sets S's next level to the first one at or beyond g in the direction of
 * S->up, with a margin of rounding behind g (a level that g has passed
 * already is then skipped by its root). */
EXACT_FN void exact_step_first(ExactStep* S, double g) {
  const double m = 1e-12 * (1.0 + fabs(g));
  S->q = 0.0;
  if (S->period > 0.0) {
    const double x = S->up ? g - m : g + m;
    double best = 0.0;
    for (int j = 0; j < S->count; ++j) {
      const double k = S->up ? ceil((x - S->lv[j]) / S->period) : floor((x - S->lv[j]) / S->period);
      const double v = S->lv[j] + S->period * k;
      if (j == 0 || (S->up ? v < best : v > best)) best = v, S->j = j, S->q = k;
    }
  } else if (S->up) {
    S->j = 0;
    while (S->j < S->count && S->lv[S->j] < g - m) ++S->j;
  } else {
    S->j = S->count - 1;
    while (S->j >= 0 && S->lv[S->j] > g + m) --S->j;
  }
}

/* The root of g(t) = level on the current piece's side of the vertex, or
 * EXACT_NONE when g does not reach the level there. */
EXACT_FN double exact_step_root(const ExactStep* S, double level) {
  const double a = S->c[2], b = S->c[1], k = S->c[0] - level;
  if (a == 0.0) return -k * S->inv_b;
  const double disc = b * b - 4.0 * a * k;
  if (disc < 0.0) return EXACT_NONE;
  const double q = -0.5 * (b + (b >= 0.0 ? sqrt(disc) : -sqrt(disc)));
  const double r0 = q / a, r1 = q != 0.0 ? k / q : r0;
  return S->right ? fmax(r0, r1) : fmin(r0, r1);
}

/* Sets up the sweep of edge e over [t0, t1] where it is a quadratic in t
 * (returns 1), or returns 0. */
EXACT_FN int exact_step_init(ExactStep* S, EXACT_GLOBAL const ExactObject* o, ExactData data,
                             int e, double x, double y, double t0, double t1) {
  S->own = 0;
  if (!exact_edge_poly(o, data, e, x, y, S->c)) {
    const int dir = exact_edge_sweep(o, data, e, x, y, t0, &S->c[0]);
    if (!dir) return 0;
    /* g is monotone over the window: one piece, in the type's direction
     * (c[1], standing for g's slope), from g(t0)'s place among the levels
     * (c[0]) */
    S->own = 1;
    S->c[1] = dir;
    S->c[2] = 0.0;
  }
  const ExactLevels L = exact_edge_levels(o, e, x, y);
  S->period = L.period;
  S->t1 = t1;
  /* The levels of one period, reduced into [0, period), in ascending order,
   * those that coincide (to rounding) once. */
  S->count = 0;
  for (int j = 0; j < L.count; ++j) {
    double v = L.offsets[j];
    if (L.period > 0.0) v -= L.period * floor(v / L.period);
    int at = S->count;
    while (at > 0 && S->lv[at - 1] > v) --at;
    const double same = 1e-12 * (1.0 + fabs(v));
    if ((at > 0 && v - S->lv[at - 1] <= same) || (at < S->count && S->lv[at] - v <= same))
      continue;
    for (int q = S->count; q > at; --q) S->lv[q] = S->lv[q - 1];
    S->lv[at] = v;
    ++S->count;
  }
  if (L.period > 0.0 && S->count > 1 &&
      S->lv[0] + L.period - S->lv[S->count - 1] <= 1e-12 * (1.0 + fabs(S->lv[0] + L.period)))
    --S->count; /* the last level is the next period's first */
  const double a = S->c[2], b = S->c[1];
  const double tv = a != 0.0 ? -b / (2.0 * a) : EXACT_NONE;
  S->inv_b = b != 0.0 ? 1.0 / b : 0.0;
  S->turns = tv > t0 && tv < t1;
  S->right = a == 0.0 || tv <= t0;
  S->end = S->turns ? tv : t1;
  /* Increasing on the right of a vertex where a > 0 and on its left where a < 0. */
  S->up = a == 0.0 ? b > 0.0 : (S->right ? a > 0.0 : a < 0.0);
  if (a == 0.0 && b == 0.0) S->count = 0; /* constant: it crosses nothing */
  exact_step_first(S, S->own ? S->c[0] : S->c[0] + t0 * (S->c[1] + t0 * S->c[2]));
  return 1;
}

/* The next crossing of S after `from` (the time of the sweep), or
 * EXACT_NONE; the state moves past it. Each level tried costs a visit of the
 * budget. */
EXACT_FN double exact_step_next(ExactStep* S, EXACT_GLOBAL const ExactObject* o, ExactData data,
                                int e, double x, double y, double from, ExactBudget* budget) {
  while (S->count > 0) {
    if (--budget->visits < 0) return EXACT_NONE;
    double r = EXACT_NONE;
    if (S->j >= 0 && S->j < S->count) {
      const double level = S->lv[S->j] + S->period * S->q;
      r = S->own ? exact_edge_root(o, data, e, x, y, level) : exact_step_root(S, level);
    }
    if (r <= from) { /* passed already (or now, with another edge): the next one */
      exact_step_move(S, 1);
      continue;
    }
    if (r <= S->end) {
      exact_step_move(S, 1);
      return r;
    }
    if (!S->turns) return EXACT_NONE;
    /* g turns before reaching this level: from the vertex it runs back
     * through the levels it crossed, starting with the last one. */
    S->turns = 0;
    S->right = 1;
    S->end = S->t1;
    exact_step_move(S, -1);
    S->up = !S->up;
  }
  return EXACT_NONE;
}

/* Whether the edge S steps through may touch a level without crossing it:
 * a linear or monotone one (swept by its type) crosses every level it
 * meets, a quadratic one may touch one only at its vertex (within 1e-9 of
 * its size there: far more than rounding). */
EXACT_FN int exact_step_may_touch(const ExactStep* S, EXACT_GLOBAL const ExactObject* o,
                                  ExactData data, int e, double x, double y) {
  if (S->own || S->c[2] == 0.0 || !S->turns) return 0;
  const double tv = S->end, g = S->c[0] + tv * (S->c[1] + tv * S->c[2]);
  const ExactLevels L = exact_edge_levels(o, e, x, y);
  return exact_level_distance(g, &L) <= 1e-9 * (1.0 + fabs(g));
}

/* The next crossing after `from` of a cached edge: stepped through its
 * levels (S, set up by exact_step_init) or searched for up to t1. */
EXACT_FN double exact_cached_next(int stepped, ExactStep* S, EXACT_GLOBAL const ExactObject* o,
                                  ExactData data, int e, double x, double y, double from,
                                  double t1, ExactBudget* budget) {
  return stepped ? exact_step_next(S, o, data, e, x, y, from, budget)
                 : exact_next_crossing(o, data, e, x, y, from, t1, budget);
}

/* The scene's colour at (x, y) and time t, with each object's hint for
 * (x, y) from `hints` (or, with none, worked out here). */
EXACT_FN ExactRgb exact_shade(EXACT_GLOBAL const ExactObject* objects, int num_objects,
                              ExactData data, const ExactHint* hints, ExactRgb background,
                              double x, double y, double t) {
  ExactRgb c = background;
  for (int i = 0; i < num_objects; ++i) {
    if (hints) {
      if (!hints[i].absent) exact_cover(objects + i, data, hints + i, x, y, t, &c);
    } else {
      ExactHint h;
      exact_hint(objects + i, data, x, y, &h);
      exact_cover(objects + i, data, &h, x, y, t, &c);
    }
  }
  return c;
}

/* The colour of the segment (a, b) between two events: the scene's inside
 * it, which is one colour but at instants where an edge only touches the
 * point without crossing it (a tangency, a ray reached and left on the same
 * side, a star's centre passing through the point), no events, so possibly
 * the midpoint. It is the colour at two of three interior times (the
 * midpoint and the golden sections), one when they agree: a single touch
 * there cannot decide it. */
EXACT_FN int exact_rgb_equal(ExactRgb p, ExactRgb q) {
  return p.r == q.r && p.g == q.g && p.b == q.b;
}

EXACT_FN ExactRgb exact_segment_colour(EXACT_GLOBAL const ExactObject* objects, int num_objects,
                                       ExactData data, const ExactHint* hints,
                                       ExactRgb background, double x, double y, double a,
                                       double b) {
  const ExactRgb m = exact_shade(objects, num_objects, data, hints, background, x, y,
                                 0.5 * (a + b));
  const ExactRgb p = exact_shade(objects, num_objects, data, hints, background, x, y,
                                 a + 0.3819660112501051 * (b - a));
  if (exact_rgb_equal(m, p)) return m;
  const ExactRgb q = exact_shade(objects, num_objects, data, hints, background, x, y,
                                 a + 0.6180339887498949 * (b - a));
  return exact_rgb_equal(p, q) ? p : m;
}

/* Edges whose next crossing exact_sample keeps per sample. */
#define EXACT_CACHE 32

/* What one sample's integration cost. */
typedef struct ExactCount {
  long events;  /* segments summed */
  int overflow; /* 1 + the object whose search ran out of budget, or 0 */
} ExactCount;

/* The filtered colour at (x, y): the filter F centred at `centre` (absolute
 * frames), support [centre - R, centre + R] = [t0, t1]. With `trace`, the
 * end of each segment is written there too (at most trace_capacity). */
EXACT_SWEEP_FN ExactRgb exact_sample(EXACT_GLOBAL const ExactObject* objects, int num_objects,
                               ExactData data, ExactRgb background, const ExactCdf* F,
                               double centre, double t0, double t1, double x, double y,
                               long budget_visits, ExactCount* count, double* trace,
                               int trace_capacity) {
  ExactRgb sum;
  sum.r = sum.g = sum.b = 0.0;
  ExactBudget budget;
  budget.visits = budget_visits;
  budget.overflow_object = -1;
  count->events = 0;
  count->overflow = 0;
  if (!(t1 > t0)) {  /* the comb: the colour at the centre */
    count->events = 1;
    return exact_shade(objects, num_objects, data, 0, background, x, y, centre);
  }
  double t = t0;
  int piece = 0;
  double Fa = exact_cdf_forward(F, t0 - centre, &piece);
  /* Each edge's next crossing, kept until the sweep reaches it (an edge
   * crosses nothing before it): at an event only the edges that fired are
   * searched again, a quadratic edge by stepping to its next level. Scenes
   * with more edges than the cache search every edge at every event. */
  double cache[EXACT_CACHE];
  ExactStep steps[EXACT_CACHE]; /* the sweep of each quadratic edge */
  int stepped[EXACT_CACHE];
  int owner[EXACT_CACHE], which[EXACT_CACHE]; /* each cached edge's object and its number there */
  int edges_total = 0;
  for (int i = 0; i < num_objects; ++i) edges_total += exact_edge_count(objects + i);
  const int cached = edges_total <= EXACT_CACHE;
  ExactHint hints[EXACT_CACHE]; /* each object's, while they fit */
  const int hinted = num_objects <= EXACT_CACHE;
  for (int i = 0; hinted && i < num_objects; ++i) {
    /* dmin bounds the distance from below (to within rounding: the margin) */
    const double margin = 1e-9 * (1.0 + objects[i].reach);
    hints[i].absent = exact_rates(objects + i, x, y, t0, t1).dmin > objects[i].reach + margin;
    if (!hints[i].absent) exact_hint(objects + i, data, x, y, hints + i);
  }
  /* Whether an edge may touch a level without crossing it: any but one
   * stepped through its levels (exact_step_may_touch). Without, the midpoint
   * gives each segment's colour. */
  int touchy = !cached;
  if (cached) {
    int k = 0;
    for (int i = 0; i < num_objects; ++i) {
      const int edges = exact_edge_count(objects + i);
      for (int e = 0; e < edges; ++e, ++k) owner[k] = i, which[k] = e;
    }
    for (k = 0; k < edges_total && !count->overflow; ++k) {
      EXACT_GLOBAL const ExactObject* o = objects + owner[k];
      if (hinted && hints[owner[k]].absent) { /* crosses nothing that shows */
        cache[k] = EXACT_NONE;
        continue;
      }
      stepped[k] = exact_step_init(&steps[k], o, data, which[k], x, y, t0, t1);
      if (!stepped[k] || exact_step_may_touch(&steps[k], o, data, which[k], x, y)) touchy = 1;
      cache[k] = exact_cached_next(stepped[k], &steps[k], o, data, which[k], x, y, t0, t1, &budget);
      if (budget.visits < 0) count->overflow = 1 + owner[k];
    }
  }
  while (t < t1 && !count->overflow) {
    double next = t1;
    if (cached) {
      for (int k = 0; k < edges_total; ++k) next = fmin(next, cache[k]);
    } else {
      for (int i = 0; i < num_objects && !count->overflow; ++i) {
        EXACT_GLOBAL const ExactObject* o = objects + i;
        if (hinted && hints[i].absent) continue;
        const int edges = exact_edge_count(o);
        for (int e = 0; e < edges; ++e) {
          const double c = exact_next_crossing(o, data, e, x, y, t, next, &budget);
          if (budget.visits < 0) {
            count->overflow = 1 + i;
            break;
          }
          if (c < next) next = c;
        }
      }
      if (count->overflow) break;
    }
    const ExactRgb L =
        touchy ? exact_segment_colour(objects, num_objects, data, hinted ? hints : 0, background,
                                      x, y, t, next)
               : exact_shade(objects, num_objects, data, hinted ? hints : 0, background, x, y,
                             0.5 * (t + next));
    const double Fb = exact_cdf_forward(F, next - centre, &piece);
    const double w = Fb - Fa;
    sum.r += L.r * w;
    sum.g += L.g * w;
    sum.b += L.b * w;
    if (trace && count->events < trace_capacity) trace[count->events] = next;
    ++count->events;
    Fa = Fb;
    t = next;
    if (cached && t < t1) {
      for (int k = 0; k < edges_total && !count->overflow; ++k)
        if (cache[k] <= t) {
          cache[k] = exact_cached_next(stepped[k], &steps[k], objects + owner[k], data, which[k], x,
                                       y, t, t1, &budget);
          if (budget.visits < 0) count->overflow = 1 + owner[k];
        }
    }
  }
  return sum;
}

/* What one pixel's samples cost. */
typedef struct ExactPixelCount {
  long events;   /* segments summed over the pixel's samples */
  long most;     /* the most of one sample */
  int overflow;  /* 1 + the object whose search ran out of budget, or 0 */
} ExactPixelCount;

/* Pixel (px, py): the weighted sum of its spatial samples, `pattern` holding
 * (dx, dy, weight) for each, in pattern order. */
EXACT_FN ExactRgb exact_pixel(EXACT_GLOBAL const ExactObject* objects, int num_objects,
                              ExactData data, ExactRgb background, const ExactCdf* F,
                              double centre, double t0, double t1, int px, int py,
                              EXACT_GLOBAL const double* pattern, int pattern_size,
                              long budget_visits, ExactPixelCount* pc) {
  ExactRgb sum;
  sum.r = sum.g = sum.b = 0.0;
  pc->events = 0;
  pc->most = 0;
  pc->overflow = 0;
  for (int j = 0; j < pattern_size; ++j) {
    ExactCount count;
    const double x = ((double)px + 0.5) + pattern[3 * j];
    const double y = ((double)py + 0.5) + pattern[3 * j + 1];
    const ExactRgb s = exact_sample(objects, num_objects, data, background, F, centre, t0, t1, x,
                                    y, budget_visits, &count, 0, 0);
    if (count.overflow > pc->overflow) pc->overflow = count.overflow;
    if (count.overflow) break; /* the frame is refused: the rest need not be worked */
    const double w = pattern[3 * j + 2];
    sum.r += w * s.r;
    sum.g += w * s.g;
    sum.b += w * s.b;
    pc->events += count.events;
    if (count.events > pc->most) pc->most = count.events;
  }
  return sum;
}

#endif
