// Integrators: how the renderer turns a frame's temporal filter into pixels.
// PassIntegrator is the emulated hardware: the frame's schedule of passes,
// each rasterized and accumulated into an AccumTarget (the multi-pass path),
// or all of them in one kernel with the same arithmetic (the fused path).
// Both cull by default (accumcl/tile_bounds.hpp): each tile evaluates only
// the objects that can touch it, and a still tile is rasterized once per
// frame with every pass's accumulation applied to it, so the frame is the
// full render's, bit for bit.
#pragma once

#include "accumcl/accum_buffer.hpp"
#include "accumcl/accum_target.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/pass_renderer.hpp"
#include "accumcl/rect.hpp"
#include "accumcl/render_stats.hpp"
#include "accumcl/schedule.hpp"
#include "accumcl/tbuffer.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <vector>

namespace accumcl {

// Called within a frame with (passes done, passes of the frame), so that a
// heavy frame shows progress; may be empty.
using PassProgress = std::function<void(std::int64_t, std::int64_t)>;

class Integrator {
 public:
  virtual ~Integrator() = default;
  // Enqueues output frame `frame`; download() then waits for it.
  virtual void enqueue(std::int64_t frame) = 0;
  virtual Image download() const = 0;
  // What the last frame cost (frames = 1).
  virtual RenderStats last_stats() const = 0;
  // Integrators with passes report them as they go (multi-pass, by chunk).
  virtual void set_pass_progress(PassProgress) {}
  // The rectangle of the frame the next enqueue() renders (a band of a
  // frame in bands, accumcl/bands.hpp): at most the buffers' size; download()
  // then holds it from its first element, row-major with its width.
  virtual void set_region(const Rect& region) = 0;

  // --split passes (Renderer::accumulate_part), for the integrators whose
  // kind's check_split() lets it through (std::logic_error otherwise):
  // passes [begin, end) of the frame's schedule, with the whole schedule's
  // weights, accumulated from CLEAR 0 without RETURN, as the accumulation
  // buffer's raw storage (AccumBuffer::download_accum_raw); and RETURN 1 of
  // such a sum (the region's rows of it), the frame's colour.
  virtual std::vector<std::uint8_t> accumulate_part(std::int64_t frame, std::size_t begin, std::size_t end);
  virtual Image return_sum(const std::vector<std::uint8_t>& raw);
  // What the last frame leaves beside it (IntegratorKind::side_images, in
  // that order): --samples auto's passes per tile.
  virtual std::vector<Image> side_images() const { return {}; }
  // The pass renderer a pass path draws with (benchmarks run its kernels);
  // null for the integrators that have none.
  virtual const PassRenderer* pass_renderer() const { return nullptr; }
};

// The multi-pass path enqueues a frame's passes kPassChunk at a time: the
// object records of one chunk are uploaded, and the host waits for the chunk
// before to finish (the upload is blocking on the same in-order queue), so
// that host memory and the queue's length stay bounded whatever N is
// (docs/render.md). The fused kernel reads every pass's records in one launch.
inline constexpr int kPassChunk = 4096;

class PassIntegrator final : public Integrator {
 public:
  using ScheduleOf = std::function<Schedule(std::int64_t frame)>;
  // Draws with `rasterizer` into the accumulation buffer or the T-buffer,
  // which it owns. `cull` false: every pass rasterizes every pixel and
  // object (--full).
  PassIntegrator(std::unique_ptr<PassRenderer> rasterizer, std::unique_ptr<AccumBuffer> buffer,
                 ScheduleOf schedule, bool fused, bool cull = true);
  PassIntegrator(std::unique_ptr<PassRenderer> rasterizer, std::unique_ptr<TBuffer> tbuffer,
                 ScheduleOf schedule, bool fused, bool cull = true);

  void enqueue(std::int64_t frame) override;
  // Passes [begin, end) of the frame's schedule (with the whole schedule's
  // weights) from begin_frame(), without end_frame(): a partial sum left in
  // the target (the fused kernels' RETURN writes only the colour buffer).
  void enqueue_part(std::int64_t frame, std::size_t begin, std::size_t end);
  Image download() const override { return target_.download_color(); }
  RenderStats last_stats() const override { return stats_; }
  void set_pass_progress(PassProgress progress) override { progress_ = std::move(progress); }
  void set_region(const Rect& region) override { rasterizer_.set_region(region); }
  // With an accumulation buffer (the T-buffer keeps no sum: std::logic_error).
  std::vector<std::uint8_t> accumulate_part(std::int64_t frame, std::size_t begin, std::size_t end) override;
  Image return_sum(const std::vector<std::uint8_t>& raw) override;
  const PassRenderer* pass_renderer() const override { return &rasterizer_; }

 private:
  std::unique_ptr<PassRenderer> own_rasterizer_;
  AccumBuffer* accum_ = nullptr;  // the target when it is an accumulation buffer
  std::unique_ptr<AccumTarget> own_target_;
  PassRenderer& rasterizer_;
  AccumTarget& target_;
  ScheduleOf schedule_;
  bool fused_ = false;
  bool cull_ = true;
  RenderStats stats_;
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

// A frame in bands of rows (accumcl/bands.hpp): enqueue() renders each band
// through `inner` (its region set, then downloaded) and copies it into one
// Image of the frame, which download() hands over (once per enqueue: the
// frame is moved out, not copied, so that a large frame is held once). The
// stats add up over the bands (RenderStats::merge_band); pass progress
// counts the passes of every band.
class BandedIntegrator final : public Integrator {
 public:
  // `inner` must outlive this; `bands` must cover the width x height frame.
  BandedIntegrator(Integrator& inner, int width, int height, int channels, std::vector<Rect> bands);

  void enqueue(std::int64_t frame) override;
  Image download() const override { return std::move(image_); }
  RenderStats last_stats() const override { return stats_; }
  void set_pass_progress(PassProgress progress) override { progress_ = std::move(progress); }
  // A frame in bands is always drawn whole: std::logic_error.
  void set_region(const Rect& region) override;
  const std::vector<Rect>& bands() const { return bands_; }

 private:
  Integrator& inner_;
  int width_, height_, channels_;
  std::vector<Rect> bands_;
  mutable Image image_;
  RenderStats stats_;
  PassProgress progress_;
};

}  // namespace accumcl
