// The colour a pass's pixel leaves: stored into the colour buffer, ACCUMulated
// by a fused kernel, or summed into the T-buffer's sub-buffers. Shared by the
// 2D rasterizer (raster.cl) and the triangle rasterizer (mesh_raster.cl), so
// that every pass renderer quantises and accumulates as the accumulation
// buffer's own ops do (kernels/accum_ops.cl, which comes first in the
// program).
#pragma OPENCL FP_CONTRACT OFF

#ifndef CHANNELS
#define CHANNELS 3
#endif

inline void raster_store(__global color_t* color, size_t base, float4 v) {
  const float c[4] = {v.x, v.y, v.z, v.w};
  for (int k = 0; k < CHANNELS; ++k) acc_color_write(color, base + k, c[k]);
}

// One pass's ACCUM w in the fused kernels: the colour quantised as the colour
// buffer would hold it, then the accumulation format's own arithmetic.
inline void fused_accum(__global acc_t* acc, size_t base, float4 v, float w) {
  const float c[4] = {v.x, v.y, v.z, v.w};
  for (int k = 0; k < CHANNELS; ++k) {
#ifdef ACC_COLOR_UNORM8
    const float ck = acc_from_unorm8(acc_to_unorm8(c[k]));
#else
    const float ck = c[k];
#endif
    acc_accum(acc, base + k, ck, w);
  }
}

// The T-buffer's sub-buffers in the fused kernels: `times` passes of colour v
// quantised to 8 bits and summed, then the scan-out of kernels/accum.cl,
// (sum + M/2) / M, written in the colour format.
inline void tbuffer_add(uint* sum, float4 v, uint times) {
  const float c[4] = {v.x, v.y, v.z, v.w};
  for (int k = 0; k < CHANNELS; ++k) sum[k] += times * (uint)acc_to_unorm8(c[k]);
}

inline void tbuffer_store(__global color_t* color, size_t base, const uint* sum, uint m) {
  for (int k = 0; k < CHANNELS; ++k) {
    const uchar q = (uchar)((sum[k] + m / 2) / m);
#ifdef ACC_COLOR_UNORM8
    color[base + k] = q;
#else
    color[base + k] = acc_from_unorm8(q);
#endif
  }
}
