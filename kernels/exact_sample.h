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

EXACT_FN void exact_cover(EXACT_GLOBAL const ExactObject* o, ExactData data, double x, double y,
                          double t, ExactRgb* c) {
  switch (o->type) {
#define EXACT_CASE(id, name, ...)             \
  case id:                               \
    name##_cover(o, data, x, y, t, c);   \
    break;
    ACCUMCL_OBJECT_TYPES(EXACT_CASE)
#undef EXACT_CASE
  }
}

/* The first time in (t0, t1] at which edge e of object o crosses one of its
 * levels (to EXACT_EPS: the end of the bracket in which the level count
 * changes), or EXACT_NONE. A bracket [a, b] is dropped when the distances
 * of g(a) and g(b) to the nearest level add up to more than D (b - a), D a
 * bound on |g'| over it: g cannot reach a level there. Visits count against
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
    const double D = exact_edge_rate(o, data, e, x, y, a, b);
    if (D == 0.0) continue; /* g is constant on [a, b]: it crosses nothing */
    /* The margin covers the rounding of g itself (a few ulps of its size):
     * without it a bracket around a crossing at constant speed, where the
     * two distances add up to D (b - a) exactly, could be dropped. */
    const double margin = 1e-13 * (1.0 + fabs(ga) + fabs(gb));
    if (exact_level_distance(ga, &L) + exact_level_distance(gb, &L) > D * (b - a) + margin)
      continue;
    const double m = 0.5 * (a + b);
    if (b - a <= EXACT_EPS || top + 2 > EXACT_STACK || !(m > a && m < b)) {
      if (exact_level_index(ga, &L) != exact_level_index(gb, &L)) return b;
      continue;
    }
    const double gm = exact_edge(o, data, e, x, y, m);
    /* Right half first on the stack, so that the left half is searched first. */
    sa[top] = m, sb[top] = b, sga[top] = gm, sgb[top] = gb, ++top;
    sa[top] = a, sb[top] = m, sga[top] = ga, sgb[top] = gm, ++top;
  }
  return EXACT_NONE;
}

/* The scene's colour at (x, y) and time t. */
EXACT_FN ExactRgb exact_shade(EXACT_GLOBAL const ExactObject* objects, int num_objects,
                              ExactData data, ExactRgb background, double x, double y, double t) {
  ExactRgb c = background;
  for (int i = 0; i < num_objects; ++i) exact_cover(objects + i, data, x, y, t, &c);
  return c;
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
EXACT_FN ExactRgb exact_sample(EXACT_GLOBAL const ExactObject* objects, int num_objects,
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
    return exact_shade(objects, num_objects, data, background, x, y, centre);
  }
  double t = t0;
  int piece = 0;
  double Fa = exact_cdf_forward(F, t0 - centre, &piece);
  /* Each edge's next crossing, kept until the sweep reaches it (an edge
   * crosses nothing before it): at an event only the edges that fired are
   * searched again. Scenes with more edges than the cache search every edge
   * at every event. */
  double cache[EXACT_CACHE];
  int edges_total = 0;
  for (int i = 0; i < num_objects; ++i) edges_total += exact_edge_count(objects + i);
  const int cached = edges_total <= EXACT_CACHE;
  if (cached) {
    int k = 0;
    for (int i = 0; i < num_objects && !count->overflow; ++i)
      for (int e = 0; e < exact_edge_count(objects + i); ++e, ++k) {
        cache[k] = exact_next_crossing(objects + i, data, e, x, y, t0, t1, &budget);
        if (budget.visits < 0) count->overflow = 1 + i;
      }
  }
  while (t < t1 && !count->overflow) {
    double next = t1;
    if (cached) {
      for (int k = 0; k < edges_total; ++k) next = fmin(next, cache[k]);
    } else {
      for (int i = 0; i < num_objects && !count->overflow; ++i) {
        EXACT_GLOBAL const ExactObject* o = objects + i;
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
    const ExactRgb L = exact_shade(objects, num_objects, data, background, x, y, 0.5 * (t + next));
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
      int k = 0;
      for (int i = 0; i < num_objects && !count->overflow; ++i)
        for (int e = 0; e < exact_edge_count(objects + i); ++e, ++k)
          if (cache[k] <= t) {
            cache[k] = exact_next_crossing(objects + i, data, e, x, y, t, t1, &budget);
            if (budget.visits < 0) count->overflow = 1 + i;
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
