// polygon (host/include/accumcl/objects/polygon.hpp): the point in the
// polygon's local frame, its bounding box, then the even-odd rule.
inline int polygon_inside(__global const float2* pts, int n, float x, float y) {
  int inside = 0;
  float2 a = pts[n - 1];
  for (int i = 0; i < n; ++i) {
    const float2 b = pts[i];
    if ((b.y > y) != (a.y > y)) {
      const float xc = b.x + (y - b.y) * (a.x - b.x) / (a.y - b.y);
      if (x < xc) inside = !inside;
    }
    a = b;
  }
  return inside;
}

inline float4 polygon_shade(RECORD_SPACE const ObjectRecord* rec, __global const float2* points,
                            __global const float* texels, float x, float y, float4 c) {
  RECORD_SPACE const PolygonRecord* r = &rec->u.polygon;
  const float dx = x - r->cx, dy = y - r->cy;
  const float lx = dx * r->cos_a + dy * r->sin_a;
  const float ly = dy * r->cos_a - dx * r->sin_a;
  if (lx >= r->min_x && lx <= r->max_x && ly >= r->min_y && ly <= r->max_y &&
      polygon_inside(points + r->first_point, (int)r->num_points, lx, ly))
    return record_color(rec);
  return c;
}

inline void polygon_advance(__private ObjectRecord* rec, __global const MotionRecord* m, float dt) {
  __private PolygonRecord* r = &rec->u.polygon;
  advance_centre_and_turn(&r->cx, &r->cy, &r->cos_a, &r->sin_a, m, dt);
}
