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
#include <span>
#include <vector>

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

// Called within a frame with (passes done, passes of the frame), so that a
// heavy frame shows progress; may be empty.
using PassProgress = std::function<void(std::int64_t, std::int64_t)>;

class Integrator {
 public:
  virtual ~Integrator() = default;
  // Enqueues output frame `frame`; download() then waits for it.
  virtual void enqueue(std::int64_t frame) = 0;
  virtual Image download() const = 0;
  virtual FrameStats last_stats() const = 0;
  // Integrators with passes report them as they go (multi-pass, by chunk).
  virtual void set_pass_progress(PassProgress) {}
};

// The multi-pass path enqueues a frame's passes kPassChunk at a time: the
// object records of one chunk are uploaded, and the host waits for the chunk
// before to finish (the upload is blocking on the same in-order queue), so
// that host memory and the queue's length stay bounded whatever N is (once,
// all N passes' records and 2N commands were queued at once: 6 GB at
// --samples 1e7). The fused kernel reads every pass's records in one launch.
inline constexpr int kPassChunk = 4096;

class PassIntegrator final : public Integrator {
 public:
  using ScheduleOf = std::function<Schedule(std::int64_t frame)>;
  // `rasterizer` and `target` must outlive the integrator.
  // `cull` false: every pass rasterizes every pixel and object (--full).
  PassIntegrator(Rasterizer& rasterizer, AccumTarget& target, ScheduleOf schedule, bool fused,
                 bool cull = true);

  void enqueue(std::int64_t frame) override;
  // Passes [begin, end) of the frame's schedule (with the whole schedule's
  // weights) from begin_frame(), without end_frame(): a partial sum left in
  // the target (the fused kernels' RETURN writes only the colour buffer).
  void enqueue_part(std::int64_t frame, std::size_t begin, std::size_t end);
  Image download() const override { return target_.download_color(); }
  FrameStats last_stats() const override { return stats_; }
  void set_pass_progress(PassProgress progress) override { progress_ = std::move(progress); }

 private:
  Rasterizer& rasterizer_;
  AccumTarget& target_;
  ScheduleOf schedule_;
  bool fused_ = false;
  bool cull_ = true;
  FrameStats stats_;
  PassProgress progress_;
  // Draws `passes` (all of `all`, or a part of it; the weights are checked
  // against the whole schedule), with end_frame() when `end`.
  void draw(std::int64_t frame, const std::vector<Pass>& all, std::span<const Pass> passes, bool end);
  // The multi-pass paths upload the passes' records kPassChunk at a time.
  void enqueue_full(std::int64_t frame, std::span<const Pass> passes, const std::vector<float>& weights,
                    bool end);
  void enqueue_culled(std::int64_t frame, std::span<const Pass> passes, const TileBounds& bounds,
                      const std::vector<float>& weights, bool end);
  // Uploads each chunk's records (blocking: the chunk before is drawn by
  // then), reports progress, and calls draw(first, count).
  void for_each_chunk(std::int64_t frame, std::span<const Pass> passes,
                      const std::function<void(std::size_t first, std::size_t count)>& draw);
};

}  // namespace accumcl
