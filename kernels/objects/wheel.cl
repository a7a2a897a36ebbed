// wheel (host/include/accumcl/objects/wheel.hpp): rim, hub, or within half a
// spoke width of the nearest spoke on its outward side.
inline float4 wheel_shade(RECORD_SPACE const ObjectRecord* rec, __global const float2* points,
                          __global const float* texels, float x, float y, float4 c) {
  RECORD_SPACE const WheelRecord* r = &rec->u.wheel;
  const float dx = x - r->cx, dy = y - r->cy;
  const float rad = sqrt(dx * dx + dy * dy);
  if (rad <= r->radius) {
    int in = rad >= r->rim_inner || rad <= r->hub_radius;
    if (!in) {
      const float u = (0.5f * atan2pi(dy, dx) - r->angle) * r->spokes;
      const float d = 2.0f * (u - rint(u)) / r->spokes;  // angle to the nearest spoke, half-turns
      in = rad * fabs(sinpi(d)) <= r->half_spoke && cospi(d) >= 0.0f;
    }
    if (in) return record_color(rec);
  }
  return c;
}

inline void wheel_advance(__private ObjectRecord* rec, __global const MotionRecord* m, float dt) {
  __private WheelRecord* r = &rec->u.wheel;
  advance_centre_and_angle(&r->cx, &r->cy, &r->angle, m, dt);
}
