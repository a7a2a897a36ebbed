// What every kernels/objects/NAME.cl shade function may use. Each one is
//   float4 NAME_shade(__global const ObjectRecord* rec, __global const float2* points,
//                     __global const float* texels, float x, float y, float4 c)
// and returns the colour at (x, y) after painting the object over c.
inline float raster_frac(float v) { return v - floor(v); }

inline float4 record_color(__global const ObjectRecord* rec) {
  return (float4)(rec->color[0], rec->color[1], rec->color[2], 1.0f);
}
