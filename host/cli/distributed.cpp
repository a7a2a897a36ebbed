#include "distributed.hpp"

#include "command.hpp"
#include "mpi_session.hpp"

#include "accumcl/error.hpp"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

namespace accumcl::cli::distributed {
namespace {

static_assert(std::is_trivially_copyable_v<RenderStats>, "job_stats sends RenderStats as bytes");

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A RenderStats as the collectives carry it, and back.
std::vector<std::uint8_t> bytes_of(const RenderStats& r) {
  std::vector<std::uint8_t> b(sizeof r);
  std::memcpy(b.data(), &r, sizeof r);
  return b;
}
RenderStats stats_of(const std::vector<std::uint8_t>& b) {
  RenderStats r;
  std::memcpy(&r, b.data(), sizeof r);
  return r;
}

// The job's totals: every rank's stats merged on rank 0 in rank order, and
// the result on every rank; the seconds are this rank's.
RenderStats job_stats(const mpi::Session& s, const RenderStats& mine, double seconds) {
  RenderStats all;
  for (const std::vector<std::uint8_t>& b : s.gather(bytes_of(mine))) all.merge(stats_of(b));
  all = stats_of(s.broadcast(bytes_of(all)));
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
  // Each frame's write is finished within its round (render_frames waits
  // for the writer), so that a failed write stops every rank within a frame.
  one.writer = sink.writer;
  // No per-pass progress: rank 0 reports whole frames, round by round.
  RenderStats mine;
  const std::int64_t rounds = total / ranks + (total % ranks != 0);
  for (std::int64_t r = 0; r < rounds; ++r) {
    if (s.root() && sink.progress) sink.progress(std::min(r * ranks, total), total);
    s.step([&] {
      const std::int64_t i = r * ranks + s.rank();
      if (i >= total) return;
      const std::int64_t k = range.first + i;
      mine.merge(accumcl::render_frames(renderer, {k, k}, one));
    });
  }
  if (s.root() && sink.progress) sink.progress(total, total);
  return job_stats(s, mine, since(t0));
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
      const auto r0 = std::chrono::steady_clock::now();
      part = renderer.accumulate_part(k, s.rank(), s.size());
      RenderStats block = renderer.integrator().last_stats();
      block.frames = 0;  // rank 0 counts the frame when it stores it
      block.render_seconds = since(r0);
      mine.merge(block);
    });
    const std::vector<std::vector<std::uint8_t>> parts = s.gather(part);
    s.step([&] {
      if (!s.root()) return;
      const auto r0 = std::chrono::steady_clock::now();
      Image frame = renderer.return_parts(parts);
      mine.render_seconds += since(r0);
      sink.store(k, std::move(frame));
      // Under MPI the frame's write ends within its step, so that a failed
      // write stops every rank within a frame; one process overlaps them.
      if (sink.writer && s.active()) sink.writer->finish();
      ++mine.frames;
    });
  }
  s.step([&] {
    if (sink.writer) sink.writer->finish();
  });
  if (sink.writer) {
    mine.write_seconds = sink.writer->busy_seconds();
    mine.write_wait_seconds = sink.writer->wait_seconds();
  }
  if (s.root() && sink.progress) sink.progress(total, total);
  return job_stats(s, mine, since(t0));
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
