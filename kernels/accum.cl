// accum.cl: the accumulation-buffer op kernels and the T-buffer kernels.
// Built after kernels/accum_ops.cl (Device::program({"accum_ops.cl",
// "accum.cl"}, accum_build_options(config))), whose functions hold the
// arithmetic.
//
// Every op kernel runs over a rectangle (the scissor box): global size
// (rect_width*channels, rect_height); element (gx, gy) is the flat index
//   base + gy*row + gx,  base = rect_y*row + rect_x*channels,  row = width*channels.

#ifndef ACC_STRIDE
#error "build kernels/accum_ops.cl before kernels/accum.cl"
#endif

inline size_t acc_rect_index(uint base, uint row) {
  return (size_t)base + (size_t)get_global_id(1) * row + get_global_id(0);
}

__kernel void accum_clear(__global acc_t* acc, uint base, uint row, float v) {
  acc_clear(acc, acc_rect_index(base, row), v);
}

__kernel void accum_accum(__global acc_t* acc, __global const color_t* col, uint base, uint row,
                          float w) {
  const size_t i = acc_rect_index(base, row);
#ifdef ACC_COLOR_UNORM8
  acc_accum_unit(acc, i, acc_color_read(col, i), w);  // colour in [0, 1]
#else
  acc_accum(acc, i, acc_color_read(col, i), w);
#endif
}

__kernel void accum_load(__global acc_t* acc, __global const color_t* col, uint base, uint row,
                         float w) {
  const size_t i = acc_rect_index(base, row);
#ifdef ACC_COLOR_UNORM8
  acc_load_unit(acc, i, acc_color_read(col, i), w);
#else
  acc_load(acc, i, acc_color_read(col, i), w);
#endif
}

__kernel void accum_add(__global acc_t* acc, uint base, uint row, float v) {
  acc_add(acc, acc_rect_index(base, row), v);
}

__kernel void accum_mult(__global acc_t* acc, uint base, uint row, float v) {
  acc_mult(acc, acc_rect_index(base, row), v);
}

__kernel void accum_return(__global const acc_t* acc, __global color_t* col, uint base, uint row,
                           float scale) {
  acc_return(acc, col, acc_rect_index(base, row), scale);
}

// ---- T-buffer ----------------------------------------------------------------
// M sub-buffers of 8-bit colour, `n` elements each, stored one after another.

// Quantises the colour buffer into sub-buffer `index` (round to nearest).
__kernel void tbuffer_commit(__global const color_t* col, __global uchar* sub, uint index,
                             uint n) {
  const size_t i = get_global_id(0);
#ifdef ACC_COLOR_UNORM8
  sub[(size_t)index * n + i] = col[i];
#else
  sub[(size_t)index * n + i] = acc_to_unorm8(col[i]);
#endif
}

// Scan-out: the equal-weight average of the M sub-buffers, rounded to the
// nearest 8-bit value with halves rounded up: (sum + M/2) / M.
__kernel void tbuffer_scanout(__global const uchar* sub, uint m, uint n, __global color_t* col) {
  const size_t i = get_global_id(0);
  uint sum = 0;
  for (uint k = 0; k < m; ++k) sum += sub[(size_t)k * n + i];
  const uchar q = (uchar)((sum + m / 2) / m);
#ifdef ACC_COLOR_UNORM8
  col[i] = q;
#else
  col[i] = acc_from_unorm8(q);
#endif
}

// ---- ACCUM from another buffer -----------------------------------------------
// AccumBuffer::accum_from runs accum_accum with another buffer of the colour
// buffer's layout in place of the colour buffer. accum_from_unorm8 reads bytes
// whatever the colour format, with the same acc_accum arithmetic
// (acc_accum_unit: the colour is known to lie in [0, 1]).

// 8-bit values k read as acc_from_unorm8(k) = k * (1.0f/255.0f) whatever the
// colour format: what ACCUM gives after uploading k/255 into an fp32 colour
// buffer (or k itself into a unorm8 one).
__kernel void accum_accum_from_unorm8(__global acc_t* acc, __global const uchar* src, uint base,
                                      uint row, float w) {
  const size_t i = acc_rect_index(base, row);
  acc_accum_unit(acc, i, acc_from_unorm8(src[i]), w);
}

// ---- ACCUM from several buffers in one launch --------------------------------
// AccumBuffer::accum_from_many: N = 1 .. 8 taps (s0 with w0 first, then s1
// with w1, ...), each with exactly the arithmetic of accum_accum with that
// source (accum_accum_from_many_N) or of accum_accum_from_unorm8
// (accum_accum_from_many_unorm8_N): per element the same operations in the
// same order as N launches of those kernels, so the storage is bit for bit
// what they give. One kernel per N, so that the body has no branch, and
// `restrict` pointers (the sources are distinct frames, never the storage),
// so that the compiler may keep an element in a register across the taps and
// vectorise the work-items as it does accum_accum's. Sources past N are not
// read.
#define ACC_MANY_PARAMS(T)                                                                    \
  __global const T *restrict s0, __global const T *restrict s1,                              \
      __global const T *restrict s2, __global const T *restrict s3,                          \
      __global const T *restrict s4, __global const T *restrict s5,                          \
      __global const T *restrict s6, __global const T *restrict s7, uint base, uint row,     \
      float w0, float w1, float w2, float w3, float w4, float w5, float w6, float w7
#define ACC_MANY_BODY(TAP, N)  \
  TAP(s0, w0)                  \
  if ((N) > 1) TAP(s1, w1)     \
  if ((N) > 2) TAP(s2, w2)     \
  if ((N) > 3) TAP(s3, w3)     \
  if ((N) > 4) TAP(s4, w4)     \
  if ((N) > 5) TAP(s5, w5)     \
  if ((N) > 6) TAP(s6, w6)     \
  if ((N) > 7) TAP(s7, w7)
#define ACC_MANY_KERNEL(NAME, T, TAP, N)                                              \
  __kernel void NAME##_##N(__global acc_t* restrict acc, ACC_MANY_PARAMS(T)) {        \
    const size_t i = acc_rect_index(base, row);                                       \
    ACC_MANY_BODY(TAP, N)                                                             \
  }
#define ACC_MANY_KERNELS(NAME, T, TAP) \
  ACC_MANY_KERNEL(NAME, T, TAP, 1)     \
  ACC_MANY_KERNEL(NAME, T, TAP, 2)     \
  ACC_MANY_KERNEL(NAME, T, TAP, 3)     \
  ACC_MANY_KERNEL(NAME, T, TAP, 4)     \
  ACC_MANY_KERNEL(NAME, T, TAP, 5)     \
  ACC_MANY_KERNEL(NAME, T, TAP, 6)     \
  ACC_MANY_KERNEL(NAME, T, TAP, 7)     \
  ACC_MANY_KERNEL(NAME, T, TAP, 8)

#ifdef ACC_COLOR_UNORM8
#define ACC_MANY_TAP(s, w) { acc_accum_unit(acc, i, acc_color_read(s, i), w); }
#else
#define ACC_MANY_TAP(s, w) { acc_accum(acc, i, acc_color_read(s, i), w); }
#endif
ACC_MANY_KERNELS(accum_accum_from_many, color_t, ACC_MANY_TAP)

#define ACC_MANY_TAP_UNORM8(s, w) { acc_accum_unit(acc, i, acc_from_unorm8(s[i]), w); }
ACC_MANY_KERNELS(accum_accum_from_many_unorm8, uchar, ACC_MANY_TAP_UNORM8)
