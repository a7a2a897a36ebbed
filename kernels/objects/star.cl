// star (host/include/accumcl/objects/star.hpp): inside the radius, in a
// coloured sector when the angle's fraction of a spoke period is below 1/2.
inline float4 star_shade(RECORD_SPACE const ObjectRecord* rec, __global const float2* points,
                         __global const float* texels, float x, float y, float4 c) {
  RECORD_SPACE const StarRecord* r = &rec->u.star;
  const float dx = x - r->cx, dy = y - r->cy;
  if (dx * dx + dy * dy <= r->radius2) {
    const float u = (0.5f * atan2pi(dy, dx) - r->angle) * r->spokes;
    if (raster_frac(u) < 0.5f) return record_color(rec);
  }
  return c;
}

inline void star_advance(__private ObjectRecord* rec, __global const MotionRecord* m, float dt) {
  __private StarRecord* r = &rec->u.star;
  advance_centre_and_angle(&r->cx, &r->cy, &r->angle, m, dt);
}
