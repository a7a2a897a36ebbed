// The rasterizer: evaluates a scene at one pass's time with the spatial
// filter's per-pixel samples, and writes the colour buffer (multi-pass path),
// or loops over every pass and accumulates per pixel with the accumulation
// buffer's own arithmetic (fused path, also for the T-buffer), or only
// rasterizes (the benchmark's floor).
//
// The host (host/src/rasterizer.cpp) does the motion: for each pass it writes
// one ObjectRecord (host/include/accumcl/object_records.h) per object holding
// that object's state at the pass's time (positions, angles and fence phases
// reduced in double precision), so the kernel only point-samples. The spatial pattern (dx, dy,
// weight) comes as a buffer too; see make_spatial_pattern in rasterizer.hpp.
//
// Rolling shutter (built with -DROLLING_SHUTTER): frame row y is exposed
// row_shift[y] frames after each pass's time (D((y + 1/2)/H - 1/2), computed
// on the host in double and rounded once). Each object's record is copied and
// moved to that time with its MotionRecord of the pass (`motion`, laid out as
// the records) by its type's NAME_advance: once per pixel and pass for the
// first RASTER_MOVED objects (a pixel's samples share its row), at each
// sample for any further ones. Without the option neither buffer is read,
// and the kernels compute what they computed before it existed.
//
// Tiles of a frame: every kernel below draws a width x height rectangle of
// the frame whose top-left pixel is (origin_x, origin_y) (0, 0 for a whole
// frame). Its buffers hold only that rectangle, indexed from its corner; a
// pixel's samples are placed in frame coordinates, origin + global id, with
// the same float arithmetic as in an untiled frame, so a frame assembled from
// tiles equals the untiled one bit for bit (accumcl/tiling.hpp).
//
// Build: Device::program(Rasterizer::kernel_files(), ...): "accum_ops.cl",
// "raster_store.cl" (the colour store, fused ACCUM and T-buffer sums),
// "object_records.h", "object_common.cl", "objects/*.cl"..., this file and
// "raster_refine.cl" (--samples auto's kernel, which uses this file's), with
// accum_build_options(config) + " -DCHANNELS=n": the colour buffer's type and conversions (color_t,
// acc_color_write) and the fused kernel's accumulation arithmetic come from
// kernels/accum_ops.cl, so every path quantises and accumulates exactly as
// the accumulation buffer's own ops do.
#pragma OPENCL FP_CONTRACT OFF

// Paints object record `r` over c at (x, y): its type's NAME_shade() in
// kernels/objects/NAME.cl.
inline float4 raster_paint(RECORD_SPACE const ObjectRecord* r, __global const float2* points,
                           __global const float* texels, float x, float y, float4 c) {
  switch (r->type) {
#define RASTER_SHADE_CASE(id, name, ...) \
  case id:                          \
    return name##_shade(r, points, texels, x, y, c);
    ACCUMCL_OBJECT_TYPES(RASTER_SHADE_CASE)
#undef RASTER_SHADE_CASE
  }
  return c;
}

#ifdef ROLLING_SHUTTER
// Record `g` moved dt frames on with its motion `m`, in a private copy.
inline ObjectRecord raster_advance(__global const ObjectRecord* g, __global const MotionRecord* m,
                                   float dt) {
  ObjectRecord r = *g;
  switch (r.type) {
#define RASTER_ADVANCE_CASE(id, name, ...) \
  case id:                            \
    name##_advance(&r, m, dt);        \
    break;
    ACCUMCL_OBJECT_TYPES(RASTER_ADVANCE_CASE)
#undef RASTER_ADVANCE_CASE
  }
  return r;
}
// The records of a pixel's first RASTER_MOVED objects are moved to its row's
// time once per pixel (its spatial samples share the row); any further ones
// at each sample.
#define RASTER_MOVED 8
#else
#define RASTER_MOVED 0
#endif

// Paints record `g` over c: as it is, or with a rolling shutter moved to the
// row's time (`moved`, done once per pixel, or here when that is null).
inline float4 raster_shade_object(__global const ObjectRecord* g, __global const MotionRecord* m,
                                  float dt, __private const ObjectRecord* moved,
                                  __global const float2* points, __global const float* texels,
                                  float x, float y, float4 c) {
#ifdef ROLLING_SHUTTER
  if (moved) return raster_paint(moved, points, texels, x, y, c);
  const ObjectRecord r = raster_advance(g, m, dt);
  return raster_paint(&r, points, texels, x, y, c);
#else
  return raster_paint(g, points, texels, x, y, c);
#endif
}

// Frame row py's time after its pass's: 0 without a rolling shutter.
inline float raster_row_shift(__global const float* row_shift, int py) {
#ifdef ROLLING_SHUTTER
  return row_shift[py];
#else
  return 0.0f;
#endif
}

// The scene's colour at (x, y) for one pass: objects painted in order over the
// background. `rec` and `mot` point at the pass's first object record and
// motion; dt: the row's time after the pass's.
inline float4 raster_shade(__global const ObjectRecord* rec, __global const MotionRecord* mot,
                           float dt, __private const ObjectRecord* moved, int num_objects,
                           __global const float2* points, __global const float* texels,
                           float4 background, float x, float y) {
  float4 c = background;
  for (int o = 0; o < num_objects; ++o)
    c = raster_shade_object(rec + o, mot + o, dt, o < RASTER_MOVED ? moved + o : 0, points,
                            texels, x, y, c);
  return c;
}

// The filtered colour of pixel (px, py) of the frame in pass `pass`: the
// weighted sum over the spatial pattern, in pattern order.
inline float4 raster_pixel(__global const ObjectRecord* records, int num_objects, int pass,
                           __global const float4* pass_offsets, __global const float4* pattern,
                           int pattern_size, __global const float2* points,
                           __global const float* texels, float4 background,
                           __global const MotionRecord* motion, __global const float* row_shift,
                           int px, int py) {
  __global const ObjectRecord* rec = records + (size_t)pass * num_objects;
  __global const MotionRecord* mot = motion + (size_t)pass * num_objects;
  const float dt = raster_row_shift(row_shift, py);
#ifdef ROLLING_SHUTTER
  ObjectRecord moved[RASTER_MOVED];
  for (int o = 0; o < min(num_objects, RASTER_MOVED); ++o)
    moved[o] = raster_advance(rec + o, mot + o, dt);
#else
  __private const ObjectRecord* moved = 0;
#endif
  const float4 po = pass_offsets[pass];
  const float cx = ((float)px + 0.5f) + po.x;
  const float cy = ((float)py + 0.5f) + po.y;
  float4 sum = (float4)(0.0f);
  for (int j = 0; j < pattern_size; ++j) {
    const float4 s = pattern[j];
    sum += s.z * raster_shade(rec, mot, dt, moved, num_objects, points, texels, background,
                              cx + s.x, cy + s.y);
  }
  return sum;
}

// Multi-pass path: one pass into the colour buffer (width*height*CHANNELS,
// interleaved), which ACCUM then reads.
__kernel void raster(__global const ObjectRecord* records, int num_objects, int pass,
                     __global const float4* pass_offsets, __global const float4* pattern,
                     int pattern_size, __global const float2* points,
                     __global const float* texels, float4 background, int width, int height,
                     int origin_x, int origin_y, __global const MotionRecord* motion,
                     __global const float* row_shift, __global color_t* color) {
  const int px = get_global_id(0), py = get_global_id(1);
  if (px >= width || py >= height) return;
  const float4 v = raster_pixel(records, num_objects, pass, pass_offsets, pattern, pattern_size,
                                points, texels, background, motion, row_shift, origin_x + px,
                                origin_y + py);
  raster_store(color, ((size_t)py * width + px) * CHANNELS, v);
}

// Benchmark floor: every pass of the frame rasterized per pixel, summed in a
// register without weights, quantisation or accumulation format, written once.
__kernel void raster_only(__global const ObjectRecord* records, int num_objects, int num_passes,
                          __global const float4* pass_offsets, __global const float4* pattern,
                          int pattern_size, __global const float2* points,
                          __global const float* texels, float4 background, int width,
                          int height, int origin_x, int origin_y,
                          __global const MotionRecord* motion, __global const float* row_shift,
                          __global float* out) {
  const int px = get_global_id(0), py = get_global_id(1);
  if (px >= width || py >= height) return;
  float sum[4] = {0.0f, 0.0f, 0.0f, 0.0f};
  for (int p = 0; p < num_passes; ++p) {
    const float4 v = raster_pixel(records, num_objects, p, pass_offsets, pattern, pattern_size,
                                  points, texels, background, motion, row_shift, origin_x + px,
                                  origin_y + py);
    const float c[4] = {v.x, v.y, v.z, v.w};
    for (int k = 0; k < CHANNELS; ++k) sum[k] += c[k];
  }
  const size_t base = ((size_t)py * width + px) * CHANNELS;
  for (int k = 0; k < CHANNELS; ++k) out[base + k] = sum[k];
}

// Fused path: CLEAR 0, then per pass the same colour (quantised as the colour
// buffer would hold it) ACCUMulated with the pass weight in pass order, then
// RETURN: the multi-pass path's arithmetic without its intermediate buffers.
// The per-pixel accumulator lives in `acc` (the accumulation buffer) so that
// every format's own storage and rounding apply. ACCUM 0 is skipped, as the
// host's AccumBuffer skips it.
__kernel void raster_fused(__global const ObjectRecord* records, int num_objects, int num_passes,
                           __global const float4* pass_offsets, __global const float4* pattern,
                           int pattern_size, __global const float2* points,
                           __global const float* texels, float4 background, int width,
                           int height, int origin_x, int origin_y,
                           __global const MotionRecord* motion, __global const float* row_shift,
                           __global acc_t* acc,
                           __global color_t* color, float return_scale) {
  const int px = get_global_id(0), py = get_global_id(1);
  if (px >= width || py >= height) return;
  const size_t base = ((size_t)py * width + px) * CHANNELS;
  for (int k = 0; k < CHANNELS; ++k) acc_clear(acc, base + k, 0.0f);
  for (int p = 0; p < num_passes; ++p) {
    const float w = pass_offsets[p].z;
    if (w == 0.0f) continue;
    fused_accum(acc, base,
                raster_pixel(records, num_objects, p, pass_offsets, pattern, pattern_size, points,
                             texels, background, motion, row_shift, origin_x + px, origin_y + py),
                w);
  }
  for (int k = 0; k < CHANNELS; ++k) acc_return(acc, color, base + k, return_scale);
}

// Fused T-buffer (--hardware tbuffer:M): each of the M passes quantised to
// 8 bits as tbuffer_commit does, then the scan-out of kernels/accum.cl,
// (sum + M/2) / M, written in the colour format.
__kernel void raster_fused_tbuffer(__global const ObjectRecord* records, int num_objects,
                                   int num_passes, __global const float4* pass_offsets,
                                   __global const float4* pattern, int pattern_size,
                                   __global const float2* points, __global const float* texels,
                                   float4 background, int width, int height, int origin_x,
                                   int origin_y, __global const MotionRecord* motion,
                                   __global const float* row_shift, __global color_t* color) {
  const int px = get_global_id(0), py = get_global_id(1);
  if (px >= width || py >= height) return;
  const size_t base = ((size_t)py * width + px) * CHANNELS;
  uint sum[4] = {0u, 0u, 0u, 0u};
  for (int p = 0; p < num_passes; ++p) {
    tbuffer_add(sum,
                raster_pixel(records, num_objects, p, pass_offsets, pattern, pattern_size, points,
                             texels, background, motion, row_shift, origin_x + px, origin_y + py),
                1u);
  }
  tbuffer_store(color, base, sum, (uint)num_passes);
}

// ---- Culling (accumcl/tile_bounds.hpp) ----------------------------------------
// The frame in tiles of get_local_size(0) x get_local_size(1) px (one
// work-group per tile), `cols` tiles across. Tile k's objects are
// entries[first[k] .. first[k + 1]): TileRecords in painter's order, each
// evaluated at a pass whose time (pass_offsets[p].w) lies in its interval.
// An object left out covers no sample of the tile at that pass, and a shade
// function returns c unchanged where its object covers nothing, so every
// pixel gets the colour of raster_pixel bit for bit.

inline float4 raster_shade_tile(__global const ObjectRecord* rec, __global const MotionRecord* mot,
                                float dt, __private const ObjectRecord* moved,
                                __global const TileRecord* list, int n, float t,
                                __global const float2* points, __global const float* texels,
                                float4 background, float x, float y) {
  float4 c = background;
  for (int e = 0; e < n; ++e) {
    const TileRecord tr = list[e];
    if (t >= tr.t_lo && t <= tr.t_hi)
      c = raster_shade_object(rec + tr.object, mot + tr.object, dt,
                              e < RASTER_MOVED ? moved + e : 0, points, texels, x, y, c);
  }
  return c;
}

// raster_pixel with the tile's list.
inline float4 raster_pixel_tile(__global const ObjectRecord* records, int num_objects, int pass,
                                __global const float4* pass_offsets, __global const float4* pattern,
                                int pattern_size, __global const float2* points,
                                __global const float* texels, float4 background,
                                __global const MotionRecord* motion,
                                __global const float* row_shift,
                                __global const TileRecord* list, int n, int px, int py) {
  __global const ObjectRecord* rec = records + (size_t)pass * num_objects;
  __global const MotionRecord* mot = motion + (size_t)pass * num_objects;
  const float dt = raster_row_shift(row_shift, py);
#ifdef ROLLING_SHUTTER
  // By list entry: the tile's objects (moved whether or not this pass draws them).
  ObjectRecord moved[RASTER_MOVED];
  for (int e = 0; e < min(n, RASTER_MOVED); ++e)
    moved[e] = raster_advance(rec + list[e].object, mot + list[e].object, dt);
#else
  __private const ObjectRecord* moved = 0;
#endif
  const float4 po = pass_offsets[pass];
  const float cx = ((float)px + 0.5f) + po.x;
  const float cy = ((float)py + 0.5f) + po.y;
  float4 sum = (float4)(0.0f);
  for (int j = 0; j < pattern_size; ++j) {
    const float4 s = pattern[j];
    sum += s.z * raster_shade_tile(rec, mot, dt, moved, list, n, po.w, points, texels,
                                   background, cx + s.x, cy + s.y);
  }
  return sum;
}

// Multi-pass path, culled: pass `pass` into the colour buffer over the listed
// tiles only (global size (T, T * count), local (T, T); group y is
// tiles[group]). The rest of the colour buffer is left as it is.
__kernel void raster_tiles(__global const ObjectRecord* records, int num_objects, int pass,
                           __global const float4* pass_offsets, __global const float4* pattern,
                           int pattern_size, __global const float2* points,
                           __global const float* texels, float4 background, int width, int height,
                           int origin_x, int origin_y, __global const MotionRecord* motion,
                           __global const float* row_shift, __global color_t* color,
                           __global const int* tiles, __global const TileRecord* entries,
                           __global const int* first, int cols) {
  const int tile = tiles[get_group_id(1)];
  const int px = (tile % cols) * (int)get_local_size(0) + (int)get_local_id(0);
  const int py = (tile / cols) * (int)get_local_size(1) + (int)get_local_id(1);
  if (px >= width || py >= height) return;
  const int e0 = first[tile];
  const float4 v = raster_pixel_tile(records, num_objects, pass, pass_offsets, pattern,
                                     pattern_size, points, texels, background, motion, row_shift,
                                     entries + e0, first[tile + 1] - e0, origin_x + px,
                                     origin_y + py);
  raster_store(color, ((size_t)py * width + px) * CHANNELS, v);
}

// Fused path, culled: raster_fused over the whole rectangle in tiles (global
// size (T * cols, T * rows), local (T, T)). A still tile (still[tile] = 1)
// is rasterized once and that colour ACCUMulated with every pass's weight
// in pass order: the same ops on the same values as the full render.
__kernel void raster_fused_tiles(__global const ObjectRecord* records, int num_objects,
                                 int num_passes, __global const float4* pass_offsets,
                                 __global const float4* pattern, int pattern_size,
                                 __global const float2* points, __global const float* texels,
                                 float4 background, int width, int height, int origin_x,
                                 int origin_y, __global const MotionRecord* motion,
                                 __global const float* row_shift, __global acc_t* acc,
                                 __global color_t* color, float return_scale,
                                 __global const TileRecord* entries, __global const int* first,
                                 __global const uchar* still) {
  const int tile = (int)(get_group_id(1) * get_num_groups(0) + get_group_id(0));
  const int px = get_global_id(0), py = get_global_id(1);
  if (px >= width || py >= height) return;
  const size_t base = ((size_t)py * width + px) * CHANNELS;
  const int e0 = first[tile], n = first[tile + 1] - e0;
  __global const TileRecord* list = entries + e0;
  for (int k = 0; k < CHANNELS; ++k) acc_clear(acc, base + k, 0.0f);
  if (still[tile]) {
    const float4 v = raster_pixel_tile(records, num_objects, 0, pass_offsets, pattern,
                                       pattern_size, points, texels, background, motion,
                                       row_shift, list, n, origin_x + px, origin_y + py);
    for (int p = 0; p < num_passes; ++p) {
      const float w = pass_offsets[p].z;
      if (w != 0.0f) fused_accum(acc, base, v, w);
    }
  } else {
    for (int p = 0; p < num_passes; ++p) {
      const float w = pass_offsets[p].z;
      if (w == 0.0f) continue;
      fused_accum(acc, base,
                  raster_pixel_tile(records, num_objects, p, pass_offsets, pattern, pattern_size,
                                    points, texels, background, motion, row_shift, list, n,
                                    origin_x + px, origin_y + py),
                  w);
    }
  }
  for (int k = 0; k < CHANNELS; ++k) acc_return(acc, color, base + k, return_scale);
}

// Fused T-buffer, culled: as raster_fused_tbuffer, in tiles as raster_fused_tiles.
__kernel void raster_fused_tbuffer_tiles(__global const ObjectRecord* records, int num_objects,
                                         int num_passes, __global const float4* pass_offsets,
                                         __global const float4* pattern, int pattern_size,
                                         __global const float2* points,
                                         __global const float* texels, float4 background,
                                         int width, int height, int origin_x, int origin_y,
                                         __global const MotionRecord* motion,
                                         __global const float* row_shift,
                                         __global color_t* color,
                                         __global const TileRecord* entries,
                                         __global const int* first,
                                         __global const uchar* still) {
  const int tile = (int)(get_group_id(1) * get_num_groups(0) + get_group_id(0));
  const int px = get_global_id(0), py = get_global_id(1);
  if (px >= width || py >= height) return;
  const size_t base = ((size_t)py * width + px) * CHANNELS;
  const int e0 = first[tile], n = first[tile + 1] - e0;
  __global const TileRecord* list = entries + e0;
  uint sum[4] = {0u, 0u, 0u, 0u};
  if (still[tile]) {
    tbuffer_add(sum,
                raster_pixel_tile(records, num_objects, 0, pass_offsets, pattern, pattern_size,
                                  points, texels, background, motion, row_shift, list, n,
                                  origin_x + px, origin_y + py),
                (uint)num_passes);
  } else {
    for (int p = 0; p < num_passes; ++p)
      tbuffer_add(sum,
                  raster_pixel_tile(records, num_objects, p, pass_offsets, pattern, pattern_size,
                                    points, texels, background, motion, row_shift, list, n,
                                    origin_x + px, origin_y + py),
                  1u);
  }
  tbuffer_store(color, base, sum, (uint)num_passes);
}
