// The rasterizer (kernels/raster.cl) and its host side: the 2D scenes' pass
// renderer (accumcl/pass_renderer.hpp): the per-pass object records, and the
// kernels that draw one pass into a colour buffer or every pass of a frame
// at once, with the spatial filter's per-pixel sample pattern.
#pragma once

#include "accumcl/accum_buffer.hpp"
#include "accumcl/device.hpp"
#include "accumcl/filter.hpp"
#include "accumcl/pass_renderer.hpp"
#include "accumcl/scene.hpp"
#include "accumcl/schedule.hpp"
#include "accumcl/tile_bounds.hpp"

#include <cstdint>
#include <span>
#include <vector>

namespace accumcl {

// One record per object (accumcl/object_records.h), the object's state at
// absolute time `time` (frames), as the kernels read it. Positions, angles and
// fence phases are computed in double and rounded once.
std::vector<ObjectRecord> pack_objects(const Scene& scene, double time);
// One MotionRecord per object: its velocities at absolute time `time`, its
// accelerations and its reference point, in double rounded once (a rolling
// shutter's per-row correction, accumcl/object_records.h).
std::vector<MotionRecord> pack_motion(const Scene& scene, double time);
// The points and texels the records point into (once per scene).
RecordData pack_object_data(const Scene& scene);


class Rasterizer final : public PassRenderer {
 public:
  // `config` gives the colour format, the channels and (for the fused
  // kernel) the accumulation format; its width and height are the buffers'
  // (at most the scene's: less for a frame in bands, accumcl/bands.hpp).
  // The scene must outlive the rasterizer (the Renderer owns both).
  // rolling_shutter: the readout time D (frames, --rolling-shutter): frame
  // row y is drawn at each pass's time plus D((y + 1/2)/H - 1/2), H the
  // scene's height; 0 builds the kernels without it.
  Rasterizer(const Device& device, const Scene& scene, const AccumConfig& config,
             double rolling_shutter = 0);

  const Scene& scene() const override { return scene_; }
  int channels() const override { return config_.channels; }
  double rolling_shutter() const { return rolling_shutter_; }
  const AccumConfig& config() const { return config_; }

  // The rectangle of the frame the kernels draw (frame pixels): at most
  // config's width x height, inside the scene; (0, 0, config's size) at
  // first. The buffers hold it from their start, row-major with its own
  // width; each pixel is sampled at its frame coordinates, so a tile's
  // pixels equal the untiled frame's. Throws std::invalid_argument when it
  // does not fit.
  void set_region(const Rect& region) override;
  const Rect& region() const override { return region_; }

  void set_pattern(const std::vector<SpatialSample>& pattern) override;
  // The passes of output frame `frame` (absolute time frame + t_i, offsets
  // dx_i, dy_i); uploads one set of object records per pass.
  void set_passes(std::int64_t frame, std::span<const Pass> passes) override;
  int num_passes() const { return num_passes_; }

  // Enqueues pass `pass` into `color` (width*height*channels, of the colour
  // format given at construction).
  void rasterize(int pass, const cl::Buffer& color) override;
  // Enqueues the fused kernel a target binds: for an AccumBuffer CLEAR 0,
  // ACCUM w_i of every pass, RETURN 1; for a TBuffer every pass quantised to
  // 8 bits and the scan-out average of them; into the target's buffers.
  void fused(const FusedBinding& target) override;

  // Culling (accumcl/tile_bounds.hpp). The largest distance of a pattern
  // sample from its pixel's centre (px), for plan_tile_bounds.
  double sample_reach() const { return sample_reach_; }
  // Uploads the tile bounds of the frame whose passes were set last,
  // planned over region() (plan_tile_bounds with it).
  void set_tiles(const TileBounds& bounds) override;
  // plan_tile_bounds over region() with sample_reach() and the rolling shutter.
  TileBounds tile_bounds(std::int64_t frame, std::span<const Pass> passes) const override;
  TileSet still_tiles() const override { return tile_set(still_, bounds_still_); }
  TileSet active_tiles() const override { return tile_set(active_, bounds_active_); }
  // rasterize() over `tiles` only, each object where the bounds list it.
  void rasterize_tiles(int pass, const TileSet& tiles, const cl::Buffer& color) override;
  // fused() with the bounds: each tile's listed objects only, a still tile
  // rasterized once.
  void fused_tiles(const FusedBinding& target) override;
  // --samples auto (accumcl/adaptive.hpp): over `tiles` (a list of the
  // bounds set last), every pass set ACCUMulated with its weight onto what
  // `accum` (an accumulation buffer of config()'s format) holds: no CLEAR,
  // no RETURN (kernels/raster_refine.cl).
  void accumulate_tiles(const TileSet& tiles, const cl::Buffer& accum) override;

  // Sets arguments 0..14 of a kernel with raster()'s leading signature (any
  // kernel of kernel_files(), e.g. the benchmark's raster_only)
  // (records, num_objects, pass or pass count, pass offsets, pattern, pattern
  // size, points, texels, background, the region's width, height, x, y, the
  // passes' motion records, the rows' time shifts); returns the next index.
  int set_scene_args(cl::Kernel& kernel, int pass_or_count) const;

  // The program: kernel_files() built with build_options().
  static std::vector<std::string> kernel_files();
  std::string build_options() const;

 private:
  // raster_tiles or accum_tiles over a list of tiles: the scene's arguments,
  // then the target buffer, the list and the tiles' object lists.
  void launch_tiles(cl::Kernel& kernel, int pass_or_count, const TileSet& tiles, const cl::Buffer& target);
  const Device& device_;
  const Scene& scene_;
  AccumConfig config_;
  double rolling_shutter_ = 0;
  Rect region_;
  cl::Program program_;
  cl::Kernel raster_;
  cl::Kernel fused_;
  cl::Kernel fused_tbuffer_;
  cl::Kernel raster_tiles_, fused_tiles_, fused_tbuffer_tiles_, accum_tiles_;
  TileSet tile_set(const cl::Buffer& list, int count) const;
  cl::Buffer records_;
  cl::Buffer motion_;     // MotionRecords as records_ (16 bytes unread without a rolling shutter)
  cl::Buffer row_shift_;  // per frame row, frames (likewise)
  cl::Buffer pass_offsets_;
  cl::Buffer pattern_;
  cl::Buffer points_;
  cl::Buffer texels_;
  std::size_t records_capacity_ = 0;
  std::size_t motion_capacity_ = 0;
  std::size_t offsets_capacity_ = 0;
  int pattern_size_ = 0;
  int num_passes_ = 0;
  double sample_reach_ = 0;
  // The tile bounds on the device.
  int tile_size_ = 0, tile_cols_ = 0, tile_rows_ = 0;
  int bounds_still_ = 0, bounds_active_ = 0;
  cl::Buffer entries_, first_, still_flags_, still_, active_;
  std::size_t entries_capacity_ = 0, first_capacity_ = 0, flags_capacity_ = 0,
              still_capacity_ = 0, active_capacity_ = 0;
};

}  // namespace accumcl
