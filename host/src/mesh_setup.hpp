// The host side of the triangle rasterizer (kernels/mesh_raster.h): a
// ScreenTriangle set up as the kernels read it, the per-pass bins, the
// texture table. Internal to the library (host/src/mesh_raster.cpp,
// host/src/mesh_renderer.cpp).
#pragma once

#include "accumcl/mesh_pipeline.hpp"
#include "accumcl/rect.hpp"

#include <vector>

#include "mesh_raster.h"

namespace accumcl {

// Window coordinates setup takes: |x|, |y| at most 2^29 (1/256 px, 2^21 px),
// so that every edge function fits in 64 bits.
inline constexpr long long kMeshCoordLimit = 1LL << 29;

// t and its attributes a set up from s (positive orientation: vertices 1
// and 2 swapped where s had the other). False, t and a untouched, for a
// triangle of zero area or coordinates beyond kMeshCoordLimit.
bool make_mesh_tri(const ScreenTriangle& s, MeshTri& t, MeshAttr& a);

// A region's bins: `width` px across, `height` rows down from its corner.
struct MeshTiles {
  int cols = 0, rows = 0, width = 16, height = 16;
  int count() const { return cols * rows; }
};
MeshTiles mesh_tiles(const Rect& region, int width, int height);

// The bins' size: 8 x 8 px (1 row high with a rolling shutter). Measured on
// the benchmark's sphere (docs/performance.md): 8 x 8 bins cut the
// per-pixel triangle tests against the 16 x 16 culling tiles.
inline constexpr int kMeshBin = 8;

// Bins of one set of triangles, offsets local to `list` (count() + 1).
struct MeshBins {
  std::vector<int> first, list;
};
// `order`'s triangles binned (as bin_pass, offsets from 0, no row ends).
void bin_range(const std::vector<MeshTri>& tris, int begin, int end, const Rect& region,
               const MeshTiles& tiles, double reach, MeshBins& out);

// One set of bins appended: per row of bins, cols + 1 offsets into list
// (absolute) to `first`; to `list` the indices (into tris) of `order`'s
// triangles whose box, widened by `reach` px (the spatial pattern's), meets
// each bin, in `order`'s order.
void bin_pass(const std::vector<MeshTri>& tris, const std::vector<int>& order, const Rect& region,
              const MeshTiles& tiles, double reach, std::vector<int>& first, std::vector<int>& list,
              std::vector<int>& scratch);

// The texture table and texels (RGBA floats) of `textures`; one zero entry
// when there is none.
void pack_textures(const std::vector<const Texture*>& textures, std::vector<MeshTexture>& table,
                   std::vector<float>& texels);

}  // namespace accumcl
