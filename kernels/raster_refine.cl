// Progressive refinement (--samples auto; host/src/adaptive.cpp): the listed
// tiles ACCUMulate every pass set (weight pass_offsets[p].z) onto what the
// accumulation buffer already holds, with no CLEAR and no RETURN, each object
// where the tile's bounds list it. A round of refinement is one launch: the
// tiles that have not met the tolerance add the next block of passes of the
// nested point set. Global size (T, T * count), local (T, T); group y is
// tiles[group], as raster_tiles.
//
// Build: after raster.cl in Rasterizer::kernel_files() (raster_pixel_tile
// comes from there, fused_accum from raster_store.cl, the accumulation
// format's arithmetic from accum_ops.cl).
#pragma OPENCL FP_CONTRACT OFF

__kernel void raster_accum_tiles(__global const ObjectRecord* records, int num_objects,
                                 int num_passes, __global const float4* pass_offsets,
                                 __global const float4* pattern, int pattern_size,
                                 __global const float2* points, __global const float* texels,
                                 float4 background, int width, int height, int origin_x,
                                 int origin_y, __global const MotionRecord* motion,
                                 __global const float* row_shift, __global acc_t* acc,
                                 __global const int* tiles, __global const TileRecord* entries,
                                 __global const int* first, int cols) {
  const int tile = tiles[get_group_id(1)];
  const int px = (tile % cols) * (int)get_local_size(0) + (int)get_local_id(0);
  const int py = (tile / cols) * (int)get_local_size(1) + (int)get_local_id(1);
  if (px >= width || py >= height) return;
  const size_t base = ((size_t)py * width + px) * CHANNELS;
  const int e0 = first[tile], n = first[tile + 1] - e0;
  __global const TileRecord* list = entries + e0;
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
