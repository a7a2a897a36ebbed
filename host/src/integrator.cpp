#include "accumcl/integrator.hpp"

#include "accumcl/tile_bounds.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace accumcl {

std::vector<std::uint8_t> Integrator::accumulate_part(std::int64_t, std::size_t, std::size_t) {
  throw std::logic_error("Integrator::accumulate_part: this integrator keeps no sum to split");
}

Image Integrator::return_sum(const std::vector<std::uint8_t>&) {
  throw std::logic_error("Integrator::return_sum: this integrator keeps no sum to split");
}

PassIntegrator::PassIntegrator(std::unique_ptr<PassRenderer> rasterizer, std::unique_ptr<AccumBuffer> buffer,
                               ScheduleOf schedule, bool fused, bool cull)
    : own_rasterizer_(std::move(rasterizer)),
      accum_(buffer.get()),
      own_target_(std::move(buffer)),
      rasterizer_(*own_rasterizer_),
      target_(*own_target_),
      schedule_(std::move(schedule)),
      fused_(fused),
      cull_(cull) {}

PassIntegrator::PassIntegrator(std::unique_ptr<PassRenderer> rasterizer, std::unique_ptr<TBuffer> tbuffer,
                               ScheduleOf schedule, bool fused, bool cull)
    : own_rasterizer_(std::move(rasterizer)),
      own_target_(std::move(tbuffer)),
      rasterizer_(*own_rasterizer_),
      target_(*own_target_),
      schedule_(std::move(schedule)),
      fused_(fused),
      cull_(cull) {}

std::vector<std::uint8_t> PassIntegrator::accumulate_part(std::int64_t frame, std::size_t begin, std::size_t end) {
  if (!accum_) throw std::logic_error("PassIntegrator::accumulate_part: the T-buffer keeps no sum");
  enqueue_part(frame, begin, end);
  return accum_->download_accum_raw();
}

Image PassIntegrator::return_sum(const std::vector<std::uint8_t>& raw) {
  if (!accum_) throw std::logic_error("PassIntegrator::return_sum: the T-buffer keeps no sum");
  accum_->upload_accum_raw(raw);
  accum_->ret(1.0f);
  return accum_->download_color();
}

void PassIntegrator::enqueue(std::int64_t frame) {
  const Schedule s = schedule_(frame);
  draw(frame, s.passes, s.passes, true);
}

void PassIntegrator::enqueue_part(std::int64_t frame, std::size_t begin, std::size_t end) {
  const Schedule s = schedule_(frame);
  end = std::min(end, s.passes.size());
  begin = std::min(begin, end);
  draw(frame, s.passes, std::span<const Pass>(s.passes).subspan(begin, end - begin), false);
}

void PassIntegrator::draw(std::int64_t frame, const std::vector<Pass>& all,
                          std::span<const Pass> passes, bool end) {
  std::vector<double> weights;
  for (const Pass& p : all) weights.push_back(p.weight);
  target_.check_weights(weights);
  std::vector<float> w;
  for (const Pass& p : passes) w.push_back(static_cast<float>(p.weight));
  stats_ = {};
  stats_.frames = 1;
  stats_.passes = static_cast<std::int64_t>(passes.size());
  // The fused kernels read every pass's records in their one launch; the
  // multi-pass paths upload them a chunk at a time (for_each_chunk).
  if (fused_) rasterizer_.set_passes(frame, passes);
  if (cull_) {
    const TileBounds bounds =
        rasterizer_.tile_bounds(frame, passes);
    // Nothing to leave out: the full render's kernels, which cost no lists.
    if (!bounds.culls_nothing) {
      enqueue_culled(frame, passes, bounds, w, end);
      return rasterizer_.take_stats(stats_);
    }
  }
  enqueue_full(frame, passes, w, end);
  rasterizer_.take_stats(stats_);
}

void PassIntegrator::for_each_chunk(std::int64_t frame, std::span<const Pass> passes,
                                    const std::function<void(std::size_t, std::size_t)>& draw) {
  const std::size_t n = passes.size();
  for (std::size_t first = 0; first < n; first += kPassChunk) {
    const std::size_t count = std::min<std::size_t>(kPassChunk, n - first);
    // Blocking: returns once the chunk before is drawn (same in-order queue).
    rasterizer_.set_passes(frame, passes.subspan(first, count));
    if (progress_ && n > kPassChunk) progress_(static_cast<std::int64_t>(first), static_cast<std::int64_t>(n));
    draw(first, count);
  }
}

void PassIntegrator::enqueue_full(std::int64_t frame, std::span<const Pass> passes,
                                  const std::vector<float>& weights, bool end) {
  const Rect& r = rasterizer_.region();
  stats_.pixel_passes = std::int64_t(r.width) * r.height * stats_.passes;
  if (fused_) return rasterizer_.fused(target_.fused_binding());
  target_.begin_frame();
  for_each_chunk(frame, passes, [&](std::size_t first, std::size_t count) {
    for (std::size_t i = 0; i < count; ++i) {
      rasterizer_.rasterize(static_cast<int>(i), target_.color_buffer());
      target_.add_pass(static_cast<int>(first + i), weights[first + i]);
    }
  });
  if (end) target_.end_frame();
}

void PassIntegrator::enqueue_culled(std::int64_t frame, std::span<const Pass> passes, const TileBounds& bounds,
                                    const std::vector<float>& weights, bool end) {
  std::int64_t still_pixels = 0, active_pixels = 0;
  for (std::int32_t k : bounds.still_tiles) still_pixels += bounds.pixels(k);
  for (std::int32_t k : bounds.active_tiles) active_pixels += bounds.pixels(k);
  // Still tiles are drawn once with the first pass: a block of no passes
  // (--split passes over more ranks than passes) draws none of them.
  stats_.pixel_passes = passes.empty() ? 0 : still_pixels + active_pixels * stats_.passes;
  rasterizer_.set_tiles(bounds);
  if (fused_) return rasterizer_.fused_tiles(target_.fused_binding());
  // The colour buffer keeps what a pass leaves in it: still tiles are drawn
  // once (any pass's records: only still objects reach them), active tiles
  // in every pass; then each pass's ACCUM (T-buffer: commit) over the whole
  // buffer applies that pass's op to every element, as the full render does.
  const TileSet still = rasterizer_.still_tiles(), active = rasterizer_.active_tiles();
  target_.begin_frame();
  for_each_chunk(frame, passes, [&](std::size_t first, std::size_t count) {
    if (first == 0 && still.count > 0) rasterizer_.rasterize_tiles(0, still, target_.color_buffer());
    for (std::size_t i = 0; i < count; ++i) {
      if (active.count > 0)
        rasterizer_.rasterize_tiles(static_cast<int>(i), active, target_.color_buffer());
      target_.add_pass(static_cast<int>(first + i), weights[first + i]);
    }
  });
  if (end) target_.end_frame();
}

BandedIntegrator::BandedIntegrator(Integrator& inner, int width, int height, int channels,
                                 std::vector<Rect> bands)
    : inner_(inner), width_(width), height_(height), channels_(channels), bands_(std::move(bands)) {
  std::int64_t covered = 0;
  for (const Rect& b : bands_) {
    if (b.x < 0 || b.y < 0 || b.width < 1 || b.height < 1 || b.x > width - b.width ||
        b.y > height - b.height)
      throw std::invalid_argument("BandedIntegrator: a band outside the frame");
    covered += std::int64_t(b.width) * b.height;
  }
  if (covered != std::int64_t(width) * height)
    throw std::invalid_argument("BandedIntegrator: the bands do not cover the frame once");
}

void BandedIntegrator::set_region(const Rect&) {
  throw std::logic_error("BandedIntegrator::set_region: a frame in bands is drawn whole");
}

void BandedIntegrator::enqueue(std::int64_t frame) {
  image_ = Image(width_, height_, channels_);
  stats_ = {};
  const auto bands = static_cast<std::int64_t>(bands_.size());
  std::int64_t i = 0;
  struct Unset {  // the inner callback refers to this call's locals
    Integrator& inner;
    ~Unset() { inner.set_pass_progress({}); }
  } unset{inner_};
  if (progress_)
    inner_.set_pass_progress([&](std::int64_t done, std::int64_t n) { progress_(i * n + done, bands * n); });
  for (; i < bands; ++i) {
    const Rect& b = bands_[static_cast<std::size_t>(i)];
    inner_.set_region(b);
    inner_.enqueue(frame);
    const Image part = inner_.download();
    // The band is the first b.width * b.height pixels of `part`, row-major.
    const auto row = static_cast<std::size_t>(b.width) * static_cast<std::size_t>(channels_);
    for (int y = 0; y < b.height; ++y)
      std::memcpy(&image_.at(b.x, b.y + y, 0), part.pixels.data() + static_cast<std::size_t>(y) * row,
                  row * sizeof(float));
    stats_.merge_band(inner_.last_stats());
  }
}

}  // namespace accumcl
