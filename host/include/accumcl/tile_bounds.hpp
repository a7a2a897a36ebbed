// Per-tile time bounds: which objects can touch which tile of a frame, and
// during which part of the frame's time, so that the rasterizer evaluates
// only those, and draws a tile that nothing moving touches (a still tile)
// once per frame. docs/render.md, "Culling". Pure maths: no OpenCL here.
#pragma once

#include "accumcl/rect.hpp"
#include "accumcl/scene.hpp"
#include "accumcl/schedule.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace accumcl {

// Tiles of 16 x 16 px, one work-group of 256 work-items each (not tuned:
// other sizes were not measured).
inline constexpr int kTileSize = 16;

// True when the object's pose is the same at every time (no velocity,
// acceleration, angular velocity or angular acceleration).
bool is_still(const SceneObject& o);

// A box holding every point the object covers at any time t in [t0, t1]
// (absolute frames): its type's bounds() swept under its motion, translation
// with acceleration and rotation (a rotating object's box becomes the disc of
// its farthest corner). Unbounded for a type that is (the fence).
Box swept_bounds(const SceneObject& o, double t0, double t1);

// One object that can touch a tile, and when: at pass times t (Pass::t,
// frames from the frame's centre) in [lo, hi]; at no other time does any
// sample of the tile's pixels fall inside it.
struct TileEntry {
  std::int32_t object = 0;  // index into Scene::objects
  double lo = 0;
  double hi = 0;
};

struct TileBounds {
  int tile_size = kTileSize;
  // The rectangle of the frame the tiles cover (the whole frame, or a band
  // of a frame in bands: accumcl/bands.hpp), in frame pixels; tile 0's
  // top-left pixel is (region.x, region.y).
  Rect region;
  int cols = 0, rows = 0;  // tiles across and down the region; tile k = row * cols + col
  // Tile k's entries are entries[first[k] .. first[k + 1]), in scene
  // (painter's) order; an object not listed covers no sample of the tile
  // during the frame.
  std::vector<std::int32_t> first;
  std::vector<TileEntry> entries;
  // Per tile: 1 when its colour is the same in every pass (no moving object
  // touches it at a pass time, and the passes share one offset or the tile
  // lists no object), so one rasterization stands for all passes.
  std::vector<std::uint8_t> still;
  std::vector<std::int32_t> still_tiles;   // the tiles with still = 1, ascending
  std::vector<std::int32_t> active_tiles;  // the others, ascending
  // Every tile is active and lists every object at every pass: culling would
  // draw what the full render draws.
  bool culls_nothing = false;

  int tiles() const { return cols * rows; }
  // Tile k's pixels inside the region (edge tiles are cut), in frame pixels,
  // and their count.
  Rect rect(int k) const;
  std::int64_t pixels(int k) const;
};

// The bounds of output frame `frame` with its passes: each tile's samples
// lie within `reach` px of its pixel centres plus each pass's (dx, dy)
// (reach: the spatial pattern's largest |offset|). Moving objects are swept
// over the passes' time range in up to 64 equal steps, so an object's
// interval in a tile is the hull of the steps whose box meets the tile,
// widened for the kernels' fp32 arithmetic. The tiles cover `region` of the
// frame (frame coordinates; the whole frame in the overload without it).
// With a rolling shutter of readout time `rolling_shutter` (frames), frame
// row y is evaluated at each pass's time plus D((y + 1/2)/H - 1/2) (H the
// scene's height): the objects are swept over those times and each interval
// is still one of pass times, so the kernels compare it with the pass's.
TileBounds plan_tile_bounds(const Scene& scene, std::int64_t frame,
                            std::span<const Pass> passes, double reach, const Rect& region,
                            double rolling_shutter = 0, int tile_size = kTileSize);
TileBounds plan_tile_bounds(const Scene& scene, std::int64_t frame,
                            std::span<const Pass> passes, double reach);

}  // namespace accumcl
