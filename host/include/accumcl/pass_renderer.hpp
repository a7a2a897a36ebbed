// What draws a pass: the one view the pass integrators (PassIntegrator,
// AdaptiveIntegrator) have of how a frame's passes become pixels. Today's
// analytic 2D rasterizer (Rasterizer, rasterizer.hpp, kernels/raster.cl) is
// the first implementation; the triangle pipeline of 3D scenes is meant to
// be the second, behind the same calls, so that no integrator changes
// (docs/architecture.md, "A new pass renderer"). make_pass_renderer picks
// the one a scene needs.
#pragma once

#include "accumcl/accum_buffer.hpp"
#include "accumcl/accum_target.hpp"
#include "accumcl/device.hpp"
#include "accumcl/filter.hpp"
#include "accumcl/rect.hpp"
#include "accumcl/render_stats.hpp"
#include "accumcl/scene.hpp"
#include "accumcl/schedule.hpp"
#include "accumcl/tile_bounds.hpp"

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace accumcl {

// One spatial sample: offset from the pixel centre (px) and weight.
struct SpatialSample {
  double dx = 0;
  double dy = 0;
  double weight = 0;
};

// The per-pixel pattern of `samples` points of a separable spatial filter
// h(x)h(y): the centred Hammersley (0,2)-net u_i = ((i+0.5)/S, phi_2(i) + 0.5/S)
// (phi_2 the base-2 radical inverse), mapped per axis through the inverse CDF
// of |h|; weights s_i / sum s_j with s_i the sign of h(dx) h(dy), so that they
// sum to 1. Each axis sees S distinct offsets. A null filter or the comb gives
// one sample at the centre. Throws InputError for samples < 1 or when the
// signed weights cancel.
std::vector<SpatialSample> make_spatial_pattern(const Filter* filter, int samples);

// Tiles of a frame on the device (a culled frame, accumcl/tile_bounds.hpp):
// `count` tile numbers (int32) in `tiles`, tiles of tile_size px, `cols`
// across the frame.
struct TileSet {
  const cl::Buffer* tiles = nullptr;
  int count = 0;
  int tile_size = 0;
  int cols = 0;
};

class PassRenderer {
 public:
  virtual ~PassRenderer() = default;

  virtual const Scene& scene() const = 0;
  virtual int channels() const = 0;
  // The rectangle of the frame the draws cover (frame pixels; a band of a
  // frame in bands): at most the buffers' size; (0, 0, their size) at first.
  virtual const Rect& region() const = 0;
  virtual void set_region(const Rect& region) = 0;
  virtual void set_pattern(const std::vector<SpatialSample>& pattern) = 0;
  // The passes of output frame `frame` (absolute time frame + t_i, offsets
  // dx_i, dy_i), which the draws below then take by index.
  virtual void set_passes(std::int64_t frame, std::span<const Pass> passes) = 0;

  // Pass `pass` into `color` (region-sized, of the colour format given at
  // construction).
  virtual void rasterize(int pass, const cl::Buffer& color) = 0;
  // Every pass in one launch, with the target's arithmetic (CLEAR 0, ACCUM
  // w_i of each pass, RETURN 1; or the T-buffer's sub-buffers and scan-out).
  virtual void fused(const FusedBinding& target) = 0;

  // Culling: which objects can reach each tile of region() when
  // (accumcl/tile_bounds.hpp), for these passes of frame `frame`.
  virtual TileBounds tile_bounds(std::int64_t frame, std::span<const Pass> passes) const = 0;
  // Uploads bounds planned for the passes set last.
  virtual void set_tiles(const TileBounds& bounds) = 0;
  virtual TileSet still_tiles() const = 0;
  virtual TileSet active_tiles() const = 0;
  // rasterize() over `tiles` only, each object where the bounds list it.
  virtual void rasterize_tiles(int pass, const TileSet& tiles, const cl::Buffer& color) = 0;
  // fused() with the bounds: each tile's listed objects only, a still tile
  // drawn once.
  virtual void fused_tiles(const FusedBinding& target) = 0;
  // --samples auto: over `tiles`, every pass set ACCUMulated with its weight
  // onto what `accum` (an accumulation buffer of the colour format's
  // config) holds: no CLEAR, no RETURN.
  virtual void accumulate_tiles(const TileSet& tiles, const cl::Buffer& accum) = 0;

  // Adds what it counted since the last call beyond pixels (the triangle
  // pipeline's triangles: RenderStats::triangles and the rest) to `stats`,
  // and starts counting again. Nothing for the 2D rasterizer.
  virtual void take_stats(RenderStats&) {}
};

// The pass renderer for `scene`: buffers of `config`'s formats and size (a
// band's rows), a rolling shutter's readout time D (frames; 0: none). The
// scene must outlive it.
std::unique_ptr<PassRenderer> make_pass_renderer(const Device& device, const Scene& scene,
                                                 const AccumConfig& config, double rolling_shutter);

}  // namespace accumcl
