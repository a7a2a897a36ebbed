// Integrators: how the renderer turns a frame's temporal filter into pixels.
// PassIntegrator is the emulated hardware: the frame's schedule of passes,
// each rasterized and accumulated into an AccumTarget (the multi-pass path),
// or all of them in one kernel with the same arithmetic (the fused path).
// Both cull by default (accumcl/tile_bounds.hpp): each tile evaluates only
// the objects that can touch it, and a still tile is rasterized once per
// frame with every pass's accumulation applied to it, so the frame is the
// full render's, bit for bit.
#pragma once

#include "accumcl/accum_target.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/rasterizer.hpp"
#include "accumcl/schedule.hpp"

#include <cstdint>
#include <functional>

namespace accumcl {

// What the last frame cost.
struct FrameStats {
  std::int64_t passes = 0;  // passes drawn (pass integrators)
  // Pixels rasterized, summed over passes (each point-samples the spatial
  // pattern): width * height * passes for a full render, less when culling.
  std::int64_t pixel_passes = 0;
  // Exact integration: segments summed per spatial sample.
  double mean_events = 0;
  std::int64_t max_events = 0;
};

class Integrator {
 public:
  virtual ~Integrator() = default;
  // Enqueues output frame `frame`; download() then waits for it.
  virtual void enqueue(std::int64_t frame) = 0;
  virtual Image download() const = 0;
  virtual FrameStats last_stats() const = 0;
};

class PassIntegrator final : public Integrator {
 public:
  using ScheduleOf = std::function<Schedule(std::int64_t frame)>;
  // `rasterizer` and `target` must outlive the integrator.
  // `cull` false: every pass rasterizes every pixel and object (--full).
  PassIntegrator(Rasterizer& rasterizer, AccumTarget& target, ScheduleOf schedule, bool fused,
                 bool cull = true);

  void enqueue(std::int64_t frame) override;
  Image download() const override { return target_.download_color(); }
  FrameStats last_stats() const override { return stats_; }

 private:
  Rasterizer& rasterizer_;
  AccumTarget& target_;
  ScheduleOf schedule_;
  bool fused_ = false;
  bool cull_ = true;
  FrameStats stats_;
  void enqueue_full(const std::vector<float>& weights);
  void enqueue_culled(const TileBounds& bounds, const std::vector<float>& weights);
};

}  // namespace accumcl
