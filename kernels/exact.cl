// Exact temporal integration (--integrate exact): every pixel's spatial
// samples (the same per-pixel pattern as the pass paths) each integrated
// exactly over the filter's support by exact_sample (kernels/exact_sample.h,
// which the C++ reference in host/src/exact.cpp compiles too).
//
// Build: Device::program({"exact_fp64.cl", "object_records.h", "exact_common.h",
// "exact/*.h"..., "exact_sample.h", "exact.cl"}, "-DCHANNELS=n").
#ifndef CHANNELS
#define CHANNELS 3
#endif

// rolling: the rolling shutter's readout time D, frames; row py is exposed
// D ((py + 1/2)/frame_height - 1/2) frames later (top rows earlier), so its
// window and centre move by that much. 0: every row at the same time, and
// the arithmetic of a global shutter untouched.
// A tile of the frame: the kernel covers the width x height rectangle whose
// top-left pixel is (origin_x, origin_y); out, events_sum and events_max hold
// that rectangle, indexed from its corner, and every sample is placed (and
// every row's shutter time taken) in frame coordinates, as untiled.
// Pixel (px, py) of the frame into entry `i` of out (CHANNELS values),
// events_sum and events_max: the arithmetic every kernel below shares.
inline void exact_one(__global const ExactObject* objects, int num_objects,
                      __global const double* points, __global const float* texels,
                      double bg_r, double bg_g, double bg_b, __global const double* pattern,
                      int pattern_size, __global const double* knots,
                      __global const double* coeffs, int pieces, double centre, double t0,
                      double t1, double rolling, int px, int py, int frame_height, long budget,
                      size_t i, __global double* out, __global int* events_sum,
                      __global int* events_max, __global int* overflow) {
  ExactData data;
  data.points = points;
  data.texels = texels;
  ExactCdf F;
  F.knots = knots;
  F.coeffs = coeffs;
  F.pieces = pieces;
  ExactRgb bg;
  bg.r = bg_r, bg.g = bg_g, bg.b = bg_b;
  ExactPixelCount count;
  if (rolling != 0.0) {
    const double shift = rolling * (((double)py + 0.5) / (double)frame_height - 0.5);
    centre += shift, t0 += shift, t1 += shift;
  }
  const ExactRgb sum = exact_pixel(objects, num_objects, data, bg, &F, centre, t0, t1, px, py,
                                   pattern, pattern_size, budget, &count);
  if (count.overflow) atomic_max(overflow, count.overflow);
  const double c[3] = {sum.r, sum.g, sum.b};
  for (int k = 0; k < CHANNELS; ++k) out[i * CHANNELS + k] = k < 3 ? c[k] : 1.0;
  events_sum[i] = (int)count.events;
  events_max[i] = (int)count.most;
}

__kernel void exact_render(__global const ExactObject* objects, int num_objects,
                           __global const double* points, __global const float* texels,
                           double bg_r, double bg_g, double bg_b, __global const double* pattern,
                           int pattern_size, __global const double* knots,
                           __global const double* coeffs, int pieces, double centre,
                           double t0, double t1, double rolling, int width, int height, int origin_x,
                           int origin_y, int frame_height, long budget,
                           __global double* out, __global int* events_sum,
                           __global int* events_max, __global int* overflow) {
  const int lx = get_global_id(0), ly = get_global_id(1);
  if (lx >= width || ly >= height) return;
  /* A sample has run out of budget: the frame is refused, so the pixels
   * not yet begun are skipped (their outputs are never read). */
  if (*(volatile __global int*)overflow) return;
  exact_one(objects, num_objects, points, texels, bg_r, bg_g, bg_b, pattern, pattern_size, knots,
            coeffs, pieces, centre, t0, t1, rolling, origin_x + lx, origin_y + ly, frame_height,
            budget, (size_t)ly * width + lx, out, events_sum, events_max, overflow);
}

// The same for a list of frame pixels (--samples auto's exact tiles and its
// probes): work-item i integrates pixels[i] (frame coordinates) into entry i.
__kernel void exact_render_list(__global const ExactObject* objects, int num_objects,
                                __global const double* points, __global const float* texels,
                                double bg_r, double bg_g, double bg_b,
                                __global const double* pattern, int pattern_size,
                                __global const double* knots, __global const double* coeffs,
                                int pieces, double centre, double t0, double t1, double rolling,
                                __global const int2* pixels, int count, int frame_height,
                                long budget, __global double* out, __global int* events_sum,
                                __global int* events_max, __global int* overflow) {
  const int i = get_global_id(0);
  if (i >= count) return;
  if (*(volatile __global int*)overflow) return;
  exact_one(objects, num_objects, points, texels, bg_r, bg_g, bg_b, pattern, pattern_size, knots,
            coeffs, pieces, centre, t0, t1, rolling, pixels[i].x, pixels[i].y, frame_height,
            budget, (size_t)i, out, events_sum, events_max, overflow);
}

// The same over whole tiles (--samples auto's exact tiles): work-group g of
// T x T work-items integrates tile tiles[g] (tile k's top-left pixel is
// ((k % cols) T, (k / cols) T)) into entries g T^2 + ly T + lx; pixels past
// the frame's edge are skipped.
__kernel void exact_render_tiles(__global const ExactObject* objects, int num_objects,
                                 __global const double* points, __global const float* texels,
                                 double bg_r, double bg_g, double bg_b,
                                 __global const double* pattern, int pattern_size,
                                 __global const double* knots, __global const double* coeffs,
                                 int pieces, double centre, double t0, double t1, double rolling,
                                 __global const int* tiles, int cols, int width, int frame_height,
                                 long budget, __global double* out, __global int* events_sum,
                                 __global int* events_max, __global int* overflow) {
  const int T = (int)get_local_size(0);
  const int g = (int)get_group_id(1), lx = (int)get_local_id(0), ly = (int)get_local_id(1);
  const int tile = tiles[g];
  const int px = (tile % cols) * T + lx, py = (tile / cols) * T + ly;
  const size_t i = ((size_t)g * T + ly) * T + lx;
  if (px >= width || py >= frame_height) {
    events_sum[i] = 0;
    events_max[i] = 0;
    return;
  }
  if (*(volatile __global int*)overflow) return;
  exact_one(objects, num_objects, points, texels, bg_r, bg_g, bg_b, pattern, pattern_size, knots,
            coeffs, pieces, centre, t0, t1, rolling, px, py, frame_height, budget, i, out,
            events_sum, events_max, overflow);
}
