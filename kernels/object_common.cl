// What every kernels/objects/NAME.cl shade function may use. Each one is
//   float4 NAME_shade(RECORD_SPACE const ObjectRecord* rec, __global const float2* points,
//                     __global const float* texels, float x, float y, float4 c)
// and returns the colour at (x, y) after painting the object over c; and
//   void NAME_advance(__private ObjectRecord* rec, __global const MotionRecord* m, float dt)
// moves a record of one pass's time to dt frames later (a rolling shutter's
// row, object_records.h, MotionRecord).
//
// RECORD_SPACE: where the records the shade functions read live. Without a
// rolling shutter they read the host's records in place (__global); with one
// (-DROLLING_SHUTTER), each is first copied and advanced to its row's time in
// private memory.
#ifdef ROLLING_SHUTTER
#define RECORD_SPACE __private
#else
#define RECORD_SPACE __global
#endif

inline float raster_frac(float v) { return v - floor(v); }

inline float4 record_color(RECORD_SPACE const ObjectRecord* rec) {
  return (float4)(rec->color[0], rec->color[1], rec->color[2], 1.0f);
}

// How far an object moves and turns in the dt frames after its record's time.
inline float2 motion_shift(__global const MotionRecord* m, float dt) {
  return (float2)(m->vel[0] * dt + 0.5f * m->acc[0] * (dt * dt),
                  m->vel[1] * dt + 0.5f * m->acc[1] * (dt * dt));
}
inline float motion_turn(__global const MotionRecord* m, float dt) {
  return m->omega * dt + 0.5f * m->alpha * (dt * dt);
}

// (cos a, sin a) turned to (cos(a + d), sin(a + d)), d = 2 pi `turns`, as
// c + ((cos d - 1) c - sin d s), with cos d - 1 = -2 sin^2(d/2) so that a
// small turn changes them by a small, accurately computed amount; no turn
// leaves them as they are.
inline void turn_by(__private float* c, __private float* s, float turns) {
  if (turns == 0.0f) return;
  const float h = sinpi(turns), sd = sinpi(2.0f * turns), cm1 = -2.0f * (h * h);
  const float c0 = *c, s0 = *s;
  *c = c0 + (cm1 * c0 - sd * s0);
  *s = s0 + (cm1 * s0 + sd * c0);
}

// A record whose block holds its centre (cx, cy) and its angle in turns (star,
// wheel), or its centre and its angle's (cos, sin) (polygon, image), moved dt
// frames on.
inline void advance_centre_and_angle(__private float* cx, __private float* cy,
                                     __private float* angle, __global const MotionRecord* m,
                                     float dt) {
  const float2 d = motion_shift(m, dt);
  *cx += d.x;
  *cy += d.y;
  *angle += motion_turn(m, dt);
}
inline void advance_centre_and_turn(__private float* cx, __private float* cy, __private float* c,
                                    __private float* s, __global const MotionRecord* m, float dt) {
  const float2 d = motion_shift(m, dt);
  *cx += d.x;
  *cy += d.y;
  turn_by(c, s, motion_turn(m, dt));
}
