// fence (host/include/accumcl/objects/fence.hpp): s is the distance along the
// fence's normal from a slat's left edge; m = s mod P from the host's 1/P
// (cheaper than fmod), corrected into [0, P).
inline float4 fence_shade(RECORD_SPACE const ObjectRecord* rec, __global const float2* points,
                          __global const float* texels, float x, float y, float4 c) {
  RECORD_SPACE const FenceRecord* r = &rec->u.fence;
  const float s = (x * r->cos_a + y * r->sin_a) - r->phase;
  float m = s - r->period * floor(s * r->inv_period);
  if (m < 0.0f) m += r->period;
  if (m >= r->period) m -= r->period;
  return m < r->slat_width ? record_color(rec) : c;
}

// Its phase is p . n mod period: at p + d and the turned normal n', the old
// phase + d . n' + p . (n' - n) (p: the reference point at the record's time).
inline void fence_advance(__private ObjectRecord* rec, __global const MotionRecord* m, float dt) {
  __private FenceRecord* r = &rec->u.fence;
  const float2 d = motion_shift(m, dt);
  const float c0 = r->cos_a, s0 = r->sin_a;
  turn_by(&r->cos_a, &r->sin_a, motion_turn(m, dt));
  r->phase += (d.x * r->cos_a + d.y * r->sin_a) +
              (m->pos[0] * (r->cos_a - c0) + m->pos[1] * (r->sin_a - s0));
}
