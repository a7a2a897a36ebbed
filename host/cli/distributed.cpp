#include "distributed.hpp"

#include "command.hpp"
#include "mpi_session.hpp"

#include "accumcl/error.hpp"

#include <algorithm>
#include <chrono>
#include <limits>
#include <string>

namespace accumcl::cli::distributed {
namespace {

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The job's totals from each rank's: frames and passes summed, the mean of
// the per-frame event means over all frames, the largest maximum.
RenderStats job_stats(const mpi::Session& s, const RenderStats& mine, double mean_sum,
                      double seconds) {
  RenderStats all;
  all.frames = s.sum(mine.frames);
  all.skipped = s.sum(mine.skipped);
  all.passes = s.sum(mine.passes);
  all.pixel_passes = s.sum(mine.pixel_passes);
  const double means = s.sum(mean_sum);
  all.mean_events = all.frames > 0 ? means / double(all.frames) : 0.0;
  all.max_events = s.max(mine.max_events);
  // --samples auto: a rank without frames offers no minimum.
  const bool has_tiles = mine.tiles > 0;
  // (-max(-x) is the minimum; a rank with none offers -INT64_MAX, whose negation does not overflow.)
  constexpr std::int64_t kNone = -std::numeric_limits<std::int64_t>::max();
  all.tile_passes_min = -s.max(has_tiles ? -mine.tile_passes_min : kNone);
  all.tile_passes_max = s.max(mine.tile_passes_max);
  all.tile_passes_mean = all.frames > 0 ? s.sum(mine.tile_passes_mean) / double(all.frames) : 0.0;
  const bool capped = mine.capped_tiles > 0;
  all.capped_x0 = -s.max(capped ? -mine.capped_x0 : kNone);
  all.capped_y0 = -s.max(capped ? -mine.capped_y0 : kNone);
  all.capped_x1 = s.max(mine.capped_x1);
  all.capped_y1 = s.max(mine.capped_y1);
  all.capped_tiles = s.sum(mine.capped_tiles);
  all.capped_pixels = s.sum(mine.capped_pixels);
  all.capped_frames = s.sum(mine.capped_frames);
  all.tiles = s.max(mine.tiles);
  if (all.tiles == 0) all.tile_passes_min = 0;
  if (all.capped_tiles == 0) all.capped_x0 = all.capped_y0 = 0;
  all.seconds = seconds;
  return all;
}

// --split frames: rounds of R frames, frame i on rank i mod R; each round ends
// in an agreement, so that a rank that fails stops every rank within a frame.
RenderStats by_frames(Renderer& renderer, const FrameRange& range, const FrameSink& sink) {
  mpi::Session& s = mpi::Session::get();
  const std::int64_t total = range.size(), ranks = s.size();
  const auto t0 = std::chrono::steady_clock::now();
  FrameSink one;
  one.store = sink.store;
  one.skip = sink.skip;
  // No per-pass progress: rank 0 reports whole frames, round by round.
  RenderStats mine;
  double mean_sum = 0;
  const std::int64_t rounds = total / ranks + (total % ranks != 0);
  for (std::int64_t r = 0; r < rounds; ++r) {
    if (s.root() && sink.progress) sink.progress(std::min(r * ranks, total), total);
    s.step([&] {
      const std::int64_t i = r * ranks + s.rank();
      if (i >= total) return;
      const std::int64_t k = range.first + i;
      const RenderStats f = accumcl::render_frames(renderer, {k, k}, one);
      mine.frames += f.frames;
      mine.skipped += f.skipped;
      mine.passes += f.passes;
      mine.pixel_passes += f.pixel_passes;
      mean_sum += f.mean_events;
      mine.max_events = std::max(mine.max_events, f.max_events);
      if (f.tiles > 0) {
        mine.tile_passes_min = mine.tiles > 0 ? std::min(mine.tile_passes_min, f.tile_passes_min) : f.tile_passes_min;
        mine.tile_passes_max = std::max(mine.tile_passes_max, f.tile_passes_max);
        mine.tile_passes_mean += f.tile_passes_mean * double(f.frames);  // summed; job_stats divides
        if (f.capped_tiles > 0) {
          const bool first = mine.capped_tiles == 0;
          mine.capped_x0 = first ? f.capped_x0 : std::min(mine.capped_x0, f.capped_x0);
          mine.capped_y0 = first ? f.capped_y0 : std::min(mine.capped_y0, f.capped_y0);
          mine.capped_x1 = std::max(mine.capped_x1, f.capped_x1);
          mine.capped_y1 = std::max(mine.capped_y1, f.capped_y1);
        }
        mine.capped_tiles += f.capped_tiles;
        mine.capped_pixels += f.capped_pixels;
        mine.capped_frames += f.capped_frames;
        mine.tiles = f.tiles;
      }
    });
  }
  if (s.root() && sink.progress) sink.progress(total, total);
  return job_stats(s, mine, mean_sum, since(t0));
}

// --split passes: every rank draws its block of each frame; the blocks meet
// on rank 0, which adds them up in rank order and stores the frame.
RenderStats by_passes(Renderer& renderer, const FrameRange& range, const FrameSink& sink) {
  mpi::Session& s = mpi::Session::get();
  with_option("--split passes", [&] { renderer.check_split(); });
  const std::int64_t total = range.size();
  const auto t0 = std::chrono::steady_clock::now();
  RenderStats mine;
  for (std::int64_t i = 0; i < total; ++i) {
    if (s.root() && sink.progress) sink.progress(i, total);
    const std::int64_t k = range.first + i;
    std::vector<std::uint8_t> part;
    s.step([&] {
      part = renderer.accumulate_part(k, s.rank(), s.size());
      mine.passes += renderer.last_passes();
      mine.pixel_passes += renderer.integrator().last_stats().pixel_passes;
    });
    const std::vector<std::vector<std::uint8_t>> parts = s.gather(part);
    s.step([&] {
      if (!s.root()) return;
      sink.store(k, renderer.return_parts(parts));
      ++mine.frames;
    });
  }
  if (s.root() && sink.progress) sink.progress(total, total);
  return job_stats(s, mine, 0.0, since(t0));
}

}  // namespace

Split parse_split(std::string_view s) {
  if (s == "frames") return Split::Frames;
  if (s == "passes") return Split::Passes;
  throw InputError("--split " + echo(std::string(s)) + ": expected frames or passes");
}

RenderStats render_frames(Renderer& renderer, const FrameRange& range, const FrameSink& sink,
                          Split split) {
  const mpi::Session& s = mpi::Session::get();
  if (split == Split::Passes) return by_passes(renderer, range, sink);
  if (!s.active()) return accumcl::render_frames(renderer, range, sink);
  if (range.last < range.first) return {};
  return by_frames(renderer, range, sink);
}

}  // namespace accumcl::cli::distributed
