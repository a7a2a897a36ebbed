// The triangle rasterizer of 3D scenes (host/src/mesh_renderer.cpp,
// docs/render.md "The triangle pipeline: rasterizer"): one work-item per
// pixel; each spatial sample of the pattern finds the nearest of the
// triangles binned to the pixel's tile for the pass (mesh_raster.h, which
// the C++ reference compiles too), and the pixel's colour goes on exactly as
// the 2D rasterizer's does (raster_store.cl): into the colour buffer, fused
// ACCUMs with each pass's weight, or the T-buffer's sums.
//
// The host's vertex stage has put each pass's jitter (dx, dy) and lens offset
// into its triangles (the projection window shifted, as accPerspective), so
// a sample sits at the pixel centre plus its pattern offset only.
//
// Bins: the region (the frame, or a band) in bins of `bin_w` px across and
// `bin_h` rows down from its corner (bin_h 1 with a rolling shutter, whose
// rows each see their own time), `cols` across and `bin_rows` down; each pass's bins row by row, a row of bins `cols + 1` offsets into
// `list`: pass p's triangles of bin (r, c) are tris[list[first[f] ..
// first[f + 1])], f = (p * bin_rows + r) * (cols + 1) + c, in submission
// order. pass_info[p]: (unused, unused, weight, t).
//
// Build: Device::program({"accum_ops.cl", "raster_store.cl", "mesh_raster.h",
// "mesh_raster.cl"}, accum_build_options(config) + " -DCHANNELS=n
// -cl-fp32-correctly-rounded-divide-sqrt").
#pragma OPENCL FP_CONTRACT OFF

#define MESH_TILE 16

#define MESH_ARGS                                                                             \
  __global const MeshTri *tris, __global const MeshAttr *attrs, __global const int *list, __global const int *first,         \
      int bin_rows, int bin_w, int bin_h, int cols, __global const float4 *pass_info, __global const float *pattern, \
      int pattern_size, __global const float *texels, __global const MeshTexture *textures,  \
      float4 background, int width, int height, int origin_x, int origin_y

// Pixel (px, py) of the region in pass p.
inline float4 mesh_pixel(__global const MeshTri* tris, __global const MeshAttr* attrs,
                         __global const int* list,
                         __global const int* first, int bin_rows, int bin_w, int bin_h, int cols,
                         __global const float* pattern, int pattern_size,
                         __global const float* texels, __global const MeshTexture* textures,
                         float4 background, int origin_x, int origin_y, int p, int px, int py) {
  const size_t f = ((size_t)p * bin_rows + py / bin_h) * (cols + 1) + px / bin_w;
  const int b = first[f];
  const int n = first[f + 1] - b;
  MrColor bg;
  bg.r = background.x;
  bg.g = background.y;
  bg.b = background.z;
  bg.a = background.w;
  const MrColor c = mr_pixel(tris, attrs, list + b, n, pattern, pattern_size, texels, textures, bg,
                             origin_x + px, origin_y + py);
  return (float4)(c.r, c.g, c.b, c.a);
}

#define MESH_PIXEL(p, px, py)                                                                  \
  mesh_pixel(tris, attrs, list, first, bin_rows, bin_w, bin_h, cols, pattern, pattern_size, texels, textures,        \
             background, origin_x, origin_y, (p), (px), (py))

// Multi-pass path: pass `pass` into the colour buffer.
__kernel void mesh_raster(MESH_ARGS, int pass, __global color_t* color) {
  const int px = get_global_id(0), py = get_global_id(1);
  if (px >= width || py >= height) return;
  raster_store(color, ((size_t)py * width + px) * CHANNELS, MESH_PIXEL(pass, px, py));
}

// Fused path: CLEAR 0, each pass's ACCUM w (0 skipped, as the host skips it), RETURN.
__kernel void mesh_fused(MESH_ARGS, int num_passes, __global acc_t* acc, __global color_t* color,
                         float return_scale) {
  const int px = get_global_id(0), py = get_global_id(1);
  if (px >= width || py >= height) return;
  const size_t base = ((size_t)py * width + px) * CHANNELS;
  for (int k = 0; k < CHANNELS; ++k) acc_clear(acc, base + k, 0.0f);
  for (int p = 0; p < num_passes; ++p) {
    const float w = pass_info[p].z;
    if (w == 0.0f) continue;
    fused_accum(acc, base, MESH_PIXEL(p, px, py), w);
  }
  for (int k = 0; k < CHANNELS; ++k) acc_return(acc, color, base + k, return_scale);
}

// Fused T-buffer: each pass quantised to 8 bits and summed, then the scan-out.
__kernel void mesh_fused_tbuffer(MESH_ARGS, int num_passes, __global color_t* color) {
  const int px = get_global_id(0), py = get_global_id(1);
  if (px >= width || py >= height) return;
  uint sum[4] = {0u, 0u, 0u, 0u};
  for (int p = 0; p < num_passes; ++p) tbuffer_add(sum, MESH_PIXEL(p, px, py), 1u);
  tbuffer_store(color, ((size_t)py * width + px) * CHANNELS, sum, (uint)num_passes);
}

// ---- Culling (accumcl/tile_bounds.hpp) ---------------------------------------
// The culling tiles are 16 x 16 px, `tile_cols` across the region (not the
// bins). The listed tiles only: global size (8, 32 * count), local (8, 8),
// a tile in four groups of one bin each: group y is quarter (y % 4) of tile
// tiles[y / 4]. The bins already hold only what can reach a pixel, so a
// tile's pixels get what the full render gives them.

// Pixel (px, py) of the region that work-item belongs to in a tile list launch.
inline int2 mesh_tile_pixel(__global const int* tiles, int tile_cols) {
  const int g = (int)get_group_id(1);
  const int tile = tiles[g / 4], q = g % 4;
  return (int2)((tile % tile_cols) * MESH_TILE + (q % 2) * 8 + (int)get_local_id(0),
                (tile / tile_cols) * MESH_TILE + (q / 2) * 8 + (int)get_local_id(1));
}

__kernel void mesh_raster_tiles(MESH_ARGS, int pass, __global color_t* color,
                                __global const int* tiles, int tile_cols) {
  const int2 pix = mesh_tile_pixel(tiles, tile_cols);
  const int px = pix.x, py = pix.y;
  if (px >= width || py >= height) return;
  raster_store(color, ((size_t)py * width + px) * CHANNELS, MESH_PIXEL(pass, px, py));
}

// --samples auto: every pass set ACCUMulated onto what acc holds (no CLEAR, no RETURN).
__kernel void mesh_accum_tiles(MESH_ARGS, int num_passes, __global acc_t* acc,
                               __global const int* tiles, int tile_cols) {
  const int2 pix = mesh_tile_pixel(tiles, tile_cols);
  const int px = pix.x, py = pix.y;
  if (px >= width || py >= height) return;
  const size_t base = ((size_t)py * width + px) * CHANNELS;
  for (int p = 0; p < num_passes; ++p) {
    const float w = pass_info[p].z;
    if (w == 0.0f) continue;
    fused_accum(acc, base, MESH_PIXEL(p, px, py), w);
  }
}

// Fused, culled: a still tile (still[tile] = 1) is drawn once, with pass 0's
// triangles, and that colour ACCUMulated with every pass's weight: the same
// ops on the same values as the full render.
__kernel void mesh_fused_tiles(MESH_ARGS, int num_passes, __global acc_t* acc,
                               __global color_t* color, float return_scale,
                               __global const uchar* still, int tile_cols) {
  const int px = get_global_id(0), py = get_global_id(1);
  if (px >= width || py >= height) return;
  const int tile = (py / MESH_TILE) * tile_cols + px / MESH_TILE;
  const size_t base = ((size_t)py * width + px) * CHANNELS;
  for (int k = 0; k < CHANNELS; ++k) acc_clear(acc, base + k, 0.0f);
  if (still[tile]) {
    const float4 v = MESH_PIXEL(0, px, py);
    for (int p = 0; p < num_passes; ++p) {
      const float w = pass_info[p].z;
      if (w != 0.0f) fused_accum(acc, base, v, w);
    }
  } else {
    for (int p = 0; p < num_passes; ++p) {
      const float w = pass_info[p].z;
      if (w == 0.0f) continue;
      fused_accum(acc, base, MESH_PIXEL(p, px, py), w);
    }
  }
  for (int k = 0; k < CHANNELS; ++k) acc_return(acc, color, base + k, return_scale);
}

__kernel void mesh_fused_tbuffer_tiles(MESH_ARGS, int num_passes, __global color_t* color,
                                       __global const uchar* still, int tile_cols) {
  const int px = get_global_id(0), py = get_global_id(1);
  if (px >= width || py >= height) return;
  const int tile = (py / MESH_TILE) * tile_cols + px / MESH_TILE;
  uint sum[4] = {0u, 0u, 0u, 0u};
  if (still[tile]) {
    tbuffer_add(sum, MESH_PIXEL(0, px, py), (uint)num_passes);
  } else {
    for (int p = 0; p < num_passes; ++p) tbuffer_add(sum, MESH_PIXEL(p, px, py), 1u);
  }
  tbuffer_store(color, ((size_t)py * width + px) * CHANNELS, sum, (uint)num_passes);
}
