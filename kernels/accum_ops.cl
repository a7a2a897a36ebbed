// accum_ops.cl: the per-format arithmetic of the emulated accumulation buffer.
//
// This file defines types and inline functions only (no kernels), so that any
// program can put it first: kernels/accum.cl (the op kernels) and fused
// kernels of other modules, e.g. Device::program({"accum_ops.cl", "raster.cl"},
// accum_build_options(config)). It compiles on its own. The plain C++ model
// with the same operations in the same order is host/src/reference_accum.cpp;
// docs/accum.md and docs/precision.md describe the formats.
//
// Build options (accumcl::accum_build_options(config) writes them):
//   -DACC_FMT_FP32 | -DACC_FMT_FP64 | -DACC_FMT_FP32C | -DACC_FMT_FP16 | -DACC_FMT_SNORM16
//                           the accumulation format (FP32 when none is given)
//   -DACC_COLOR_UNORM8      the colour buffer holds uchar (else float)
//   -DACC_OVERFLOW_SATURATE snorm16 saturates at the int16 range (else wraps, as Mesa)
//
// Types and constants:
//   acc_t        element type of the __global accumulation storage
//   ACC_STRIDE   acc_t elements per colour element (2 for fp32c: hi, lo
//                interleaved; 1 otherwise). Allocate width*height*channels*
//                ACC_STRIDE*sizeof(acc_t) bytes (accumcl::accum_bytes_per_element).
//   color_t      float or uchar, the colour buffer's element type
//
// Functions. `i` is the flat element index (y*width + x)*channels + c, the
// same in the colour and the accumulation buffer (the functions apply
// ACC_STRIDE themselves). Values are floats in colour units.
//   uchar acc_to_unorm8(float v)      Mesa's float_to_ubyte: 0 for v <= 0 and NaN,
//                                     255 for v >= 1, else round(v*255) via
//                                     v*(255/256) + 32768 (round to nearest)
//   float acc_from_unorm8(uchar k)    k * (1.0f/255.0f), as Mesa unpacks RGBA8
//   float acc_color_read(__global const color_t* col, size_t i)
//   void  acc_color_write(__global color_t* col, size_t i, float v)  (unorm8: acc_to_unorm8)
//   void  acc_clear(__global acc_t* acc, size_t i, float v)   CLEAR v (v already clamped to [-1,1])
//   void  acc_accum(__global acc_t* acc, size_t i, float c, float w)  ACCUM: acc += w*c
//   void  acc_load (__global acc_t* acc, size_t i, float c, float w)  LOAD:  acc  = w*c
//   void  acc_accum_unit(__global acc_t* acc, size_t i, float c, float w)
//   void  acc_load_unit (__global acc_t* acc, size_t i, float c, float w)
//                                     the same results as acc_accum / acc_load for a
//                                     colour c known to lie in [0, 1] (acc_from_unorm8
//                                     values); faster for snorm16, see below
//   void  acc_add  (__global acc_t* acc, size_t i, float v)   ADD v
//   void  acc_mult (__global acc_t* acc, size_t i, float v)   MULT v
//   float acc_return_value(__global const acc_t* acc, size_t i, float scale)
//                                     the RETURN value before it is stored; `scale`
//                                     is accumcl::accum_return_scale(format, v),
//                                     computed on the host (v/32767 for snorm16,
//                                     v otherwise: OpenCL's float division need
//                                     not be correctly rounded)
//   void  acc_return(__global const acc_t* acc, __global color_t* col, size_t i, float scale)
//   float acc_value(__global const acc_t* acc, size_t i)   the content in colour units
//
// A fused kernel that draws into an 8-bit colour buffer quantises each
// subframe first, acc_accum(acc, i, acc_from_unorm8(acc_to_unorm8(v)), w),
// which is what the multi-pass path computes.
//
// Skipped ops: like Mesa, the host does not launch ACCUM 0, ADD 0 and MULT 1
// at all; a fused kernel that wants identical results should skip them too.
//
// Contraction of a*b+c into FMA is switched off from here to the end of the
// program: every format must equal its C++ reference bit for bit.
#pragma OPENCL FP_CONTRACT OFF

#if !defined(ACC_FMT_FP32) && !defined(ACC_FMT_FP64) && !defined(ACC_FMT_FP32C) && \
    !defined(ACC_FMT_FP16) && !defined(ACC_FMT_SNORM16)
#define ACC_FMT_FP32
#endif

#if defined(ACC_FMT_FP64)
#pragma OPENCL EXTENSION cl_khr_fp64 : enable
#endif

#ifdef ACC_COLOR_UNORM8
typedef uchar color_t;
#else
typedef float color_t;
#endif

#if defined(ACC_FMT_FP32)
typedef float acc_t;
#define ACC_STRIDE 1
#elif defined(ACC_FMT_FP64)
typedef double acc_t;
#define ACC_STRIDE 1
#elif defined(ACC_FMT_FP32C)
typedef float acc_t;
#define ACC_STRIDE 2
#elif defined(ACC_FMT_FP16)
typedef ushort acc_t;  // binary16 bits (acc_half_to_float / acc_float_to_half)
#define ACC_STRIDE 1
#elif defined(ACC_FMT_SNORM16)
typedef short acc_t;
#define ACC_STRIDE 1
#endif

// ---- colour buffer ---------------------------------------------------------

inline uchar acc_to_unorm8(float v) {
  if (!(v > 0.0f)) return (uchar)0;
  if (v >= 1.0f) return (uchar)255;
  const float t = v * (255.0f / 256.0f) + 32768.0f;
  return (uchar)(as_uint(t) & 0xffu);
}

inline float acc_from_unorm8(uchar k) { return (float)k * (1.0f / 255.0f); }

inline float acc_color_read(__global const color_t* col, size_t i) {
#ifdef ACC_COLOR_UNORM8
  return acc_from_unorm8(col[i]);
#else
  return col[i];
#endif
}

inline void acc_color_write(__global color_t* col, size_t i, float v) {
#ifdef ACC_COLOR_UNORM8
  col[i] = acc_to_unorm8(v);
#else
  col[i] = v;
#endif
}

// ---- snorm16 (Mesa's RGBA_SNORM16) ------------------------------------------

#if defined(ACC_FMT_SNORM16)
// C's (int) conversion as x86's cvttss2si performs it: toward zero, and
// INT_MIN for NaN and values outside the int32 range.
inline int acc_trunc_i32(float x) {
  return (x >= -2147483648.0f && x < 2147483648.0f) ? (int)x : (int)0x80000000;
}

#ifdef ACC_OVERFLOW_SATURATE
inline short acc_to_i16(float x) {  // toward zero, clamped to the int16 range, NaN -> 0
  if (!(x == x)) return (short)0;
  if (x >= 32767.0f) return (short)32767;
  if (x <= -32768.0f) return (short)-32768;
  return (short)(int)x;
}
inline short acc_fit_i16(int v) { return (short)clamp(v, -32768, 32767); }
#else
// (GLshort)(float) as Mesa's compiled code does it: truncate to int32, keep
// the low 16 bits.
inline short acc_to_i16(float x) { return as_short((ushort)(uint)acc_trunc_i32(x)); }
inline short acc_fit_i16(int v) { return as_short((ushort)(uint)v); }
#endif

// For c in [0, 1] and |w*32767| < 2^31: |c*(w*32767)| <= |w*32767| < 2^31
// (rounding is monotonic and c*s is exact for c = 1), so the product lies in
// the int32 range, where a plain (int) conversion is C's truncation and
// acc_trunc_i32's range test can be skipped. The test on the scale is the
// same for every work-item: a uniform branch, which PoCL keeps outside its
// vectorised work-item loop. Without the per-element compare and select the
// 1024^2 RGBA ACCUM kernel runs about 15% faster (docs/performance.md).
inline bool acc_unit_in_range(float scale) { return fabs(scale) < 2147483648.0f; }
inline short acc_unit_to_i16(float x) {  // x known to lie in the int32 range
#ifdef ACC_OVERFLOW_SATURATE
  return convert_short_sat((int)x);  // = acc_to_i16(x) there: no NaN, trunc then clamp
#else
  return as_short((ushort)(uint)(int)x);
#endif
}
#endif

// ---- fp16: IEEE binary16 in integer arithmetic ------------------------------
// The same conversions as accumcl::float_to_half / half_to_float on the host,
// written without branches so that PoCL vectorises them (its vload_half /
// vstore_half_rte are scalar calls). tests/test_accum.cpp checks them against
// vstore_half_rte.

#if defined(ACC_FMT_FP16)
inline float acc_half_to_float(ushort h) {
  const uint sign = ((uint)h & 0x8000u) << 16;
  const uint e = ((uint)h >> 10) & 0x1fu;
  const uint m = (uint)h & 0x3ffu;
  const float sub = as_float(sign | as_uint((float)m * 0x1p-24f));  // exact
  const uint wide = e == 31u ? (sign | 0x7f800000u | (m << 13)) : (sign | ((e + 112u) << 23) | (m << 13));
  return e == 0u ? sub : as_float(wide);
}

// Round to nearest even; overflow to infinity; subnormals kept; NaN -> 0x7e00.
inline ushort acc_float_to_half(float v) {
  const uint x = as_uint(v);
  const uint sign = (x >> 16) & 0x8000u;
  const uint ax = x & 0x7fffffffu;
  // |v| < 2^-14, a subnormal half or zero: adding 0.5 rounds |v| to a multiple
  // of 2^-24 (the ulp of 0.5), to nearest even; the low bits are the half.
  const uint sub = as_uint(as_float(ax) + 0.5f) - 0x3f000000u;
  // a normal half: rebias the exponent, add 0xfff plus the lowest kept bit
  // (rounding to nearest even), and drop 13 mantissa bits; a carry into
  // exponent 31 gives infinity as it should.
  const uint norm = (ax + 0xc8000fffu + ((ax >> 13) & 1u)) >> 13;  // 0xc8000000 = (15 - 127) << 23
  uint r = ax < 0x38800000u ? sub : norm;
  r = ax >= 0x47800000u ? 0x7c00u : r;  // >= 2^16: infinity
  r = ax > 0x7f800000u ? 0x7e00u : r;   // NaN
  return (ushort)(sign | r);
}
#endif

// ---- fp32c: (hi, lo) pairs -------------------------------------------------

#if defined(ACC_FMT_FP32C)
// Knuth's TwoSum: s + e == a + b exactly.
inline float2 acc_two_sum(float a, float b) {
  const float s = a + b;
  const float bv = s - a;
  const float av = s - bv;
  return (float2)(s, (a - av) + (b - bv));
}

// (hi, lo) += p + ep, where ep is p's own rounding error; renormalised so
// that hi = fl(hi + lo).
inline void acc_fp32c_add(__global float* acc, size_t i, float p, float ep) {
  const float hi = acc[2 * i];
  const float lo = acc[2 * i + 1];
  const float2 st = acc_two_sum(hi, p);
  const float l = lo + (st.y + ep);
  const float2 r = acc_two_sum(st.x, l);
  // On overflow TwoSum's error term is inf - inf: keep the infinity, no NaN.
  acc[2 * i] = isfinite(st.x) ? r.x : st.x;
  acc[2 * i + 1] = isfinite(st.x) ? r.y : 0.0f;
}
#endif

// ---- the ops ---------------------------------------------------------------

inline void acc_clear(__global acc_t* acc, size_t i, float v) {
#if defined(ACC_FMT_FP32)
  acc[i] = v;
#elif defined(ACC_FMT_FP64)
  acc[i] = (double)v;
#elif defined(ACC_FMT_FP32C)
  acc[2 * i] = v;
  acc[2 * i + 1] = 0.0f;
#elif defined(ACC_FMT_FP16)
  acc[i] = acc_float_to_half(v);
#elif defined(ACC_FMT_SNORM16)
  acc[i] = (short)((((int)(65535.0f * v)) - 1) / 2);  // Mesa's FLOAT_TO_SHORT
#endif
}

inline void acc_accum(__global acc_t* acc, size_t i, float c, float w) {
#if defined(ACC_FMT_FP32)
  acc[i] = acc[i] + w * c;
#elif defined(ACC_FMT_FP64)
  acc[i] = acc[i] + (double)w * (double)c;
#elif defined(ACC_FMT_FP32C)
  const float p = w * c;
  acc_fp32c_add(acc, i, p, fma(w, c, -p));
#elif defined(ACC_FMT_FP16)
  acc[i] = acc_float_to_half(acc_half_to_float(acc[i]) + w * c);
#elif defined(ACC_FMT_SNORM16)
  const float scale = w * 32767.0f;
  acc[i] = acc_fit_i16((int)acc[i] + (int)acc_to_i16(c * scale));
#endif
}

inline void acc_load(__global acc_t* acc, size_t i, float c, float w) {
#if defined(ACC_FMT_FP32)
  acc[i] = w * c;
#elif defined(ACC_FMT_FP64)
  acc[i] = (double)w * (double)c;
#elif defined(ACC_FMT_FP32C)
  const float p = w * c;
  acc[2 * i] = p;
  acc[2 * i + 1] = isfinite(p) ? fma(w, c, -p) : 0.0f;
#elif defined(ACC_FMT_FP16)
  acc[i] = acc_float_to_half(w * c);
#elif defined(ACC_FMT_SNORM16)
  const float scale = w * 32767.0f;
  acc[i] = acc_to_i16(c * scale);
#endif
}

// acc_accum and acc_load for c in [0, 1]: the same results.
inline void acc_accum_unit(__global acc_t* acc, size_t i, float c, float w) {
#if defined(ACC_FMT_SNORM16)
  const float scale = w * 32767.0f;
  if (acc_unit_in_range(scale))
    acc[i] = acc_fit_i16((int)acc[i] + (int)acc_unit_to_i16(c * scale));
  else
    acc_accum(acc, i, c, w);
#else
  acc_accum(acc, i, c, w);
#endif
}

inline void acc_load_unit(__global acc_t* acc, size_t i, float c, float w) {
#if defined(ACC_FMT_SNORM16)
  const float scale = w * 32767.0f;
  if (acc_unit_in_range(scale))
    acc[i] = acc_unit_to_i16(c * scale);
  else
    acc_load(acc, i, c, w);
#else
  acc_load(acc, i, c, w);
#endif
}

inline void acc_add(__global acc_t* acc, size_t i, float v) {
#if defined(ACC_FMT_FP32)
  acc[i] = acc[i] + v;
#elif defined(ACC_FMT_FP64)
  acc[i] = acc[i] + (double)v;
#elif defined(ACC_FMT_FP32C)
  acc_fp32c_add(acc, i, v, 0.0f);
#elif defined(ACC_FMT_FP16)
  acc[i] = acc_float_to_half(acc_half_to_float(acc[i]) + v);
#elif defined(ACC_FMT_SNORM16)
  acc[i] = acc_fit_i16((int)acc[i] + (int)acc_to_i16(v * 32767.0f));
#endif
}

inline void acc_mult(__global acc_t* acc, size_t i, float v) {
#if defined(ACC_FMT_FP32)
  acc[i] = acc[i] * v;
#elif defined(ACC_FMT_FP64)
  acc[i] = acc[i] * (double)v;
#elif defined(ACC_FMT_FP32C)
  const float hi = acc[2 * i];
  const float lo = acc[2 * i + 1];
  const float p = hi * v;
  const float ep = fma(hi, v, -p);
  const float2 r = acc_two_sum(p, lo * v + ep);
  acc[2 * i] = isfinite(p) ? r.x : p;
  acc[2 * i + 1] = isfinite(p) ? r.y : 0.0f;
#elif defined(ACC_FMT_FP16)
  acc[i] = acc_float_to_half(acc_half_to_float(acc[i]) * v);
#elif defined(ACC_FMT_SNORM16)
  acc[i] = acc_to_i16((float)acc[i] * v);
#endif
}

inline float acc_return_value(__global const acc_t* acc, size_t i, float scale) {
#if defined(ACC_FMT_FP32)
  return acc[i] * scale;
#elif defined(ACC_FMT_FP64)
  return (float)(acc[i] * (double)scale);
#elif defined(ACC_FMT_FP32C)
  return (acc[2 * i] + acc[2 * i + 1]) * scale;
#elif defined(ACC_FMT_FP16)
  return acc_half_to_float(acc[i]) * scale;
#elif defined(ACC_FMT_SNORM16)
  return (float)acc[i] * scale;
#endif
}

inline void acc_return(__global const acc_t* acc, __global color_t* col, size_t i, float scale) {
  acc_color_write(col, i, acc_return_value(acc, i, scale));
}

inline float acc_value(__global const acc_t* acc, size_t i) {
#if defined(ACC_FMT_FP32)
  return acc[i];
#elif defined(ACC_FMT_FP64)
  return (float)acc[i];
#elif defined(ACC_FMT_FP32C)
  return acc[2 * i] + acc[2 * i + 1];
#elif defined(ACC_FMT_FP16)
  return acc_half_to_float(acc[i]);
#elif defined(ACC_FMT_SNORM16)
  return (float)acc[i] * (1.0f / 32767.0f);
#endif
}
