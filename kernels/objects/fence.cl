// fence (host/include/accumcl/objects/fence.hpp): s is the distance along the
// fence's normal from a slat's left edge; m = s mod P from the host's 1/P
// (cheaper than fmod), corrected into [0, P).
inline float4 fence_shade(__global const ObjectRecord* rec, __global const float2* points,
                          __global const float* texels, float x, float y, float4 c) {
  __global const FenceRecord* r = &rec->u.fence;
  const float s = (x * r->cos_a + y * r->sin_a) - r->phase;
  float m = s - r->period * floor(s * r->inv_period);
  if (m < 0.0f) m += r->period;
  if (m >= r->period) m -= r->period;
  return m < r->slat_width ? record_color(rec) : c;
}
