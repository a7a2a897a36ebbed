// The renderer: scene + temporal filter + schedule + spatial filter +
// buffers -> frames, through the integrator kind the options select
// (accumcl/integrator_kind.hpp):
// - passes (the emulated hardware): make_schedule -> per pass, draw into the
//   colour buffer (accumcl/pass_renderer.hpp) and ACCUM it with the pass
//   weight -> RETURN 1 (multi-pass); the same arithmetic in one launch
//   (--fused); or the T-buffer's M sub-buffers averaged at scan-out
//   (--hardware tbuffer:M). Culled per 16 x 16 tile unless --full.
// - exact: the N = infinity limit per spatial sample (accumcl/exact.hpp).
// - auto (--samples auto): nested passes per tile until a tolerance
//   (accumcl/adaptive.hpp).
// A frame whose buffers do not fit is drawn in bands of rows
// (accumcl/bands.hpp), the same frame bit for bit; --split passes cuts a
// frame's schedule into blocks for MPI ranks (accumulate_part, return_parts).
#pragma once

#include "accumcl/accum_buffer.hpp"
#include "accumcl/adaptive.hpp"
#include "accumcl/device.hpp"
#include "accumcl/filter.hpp"
#include "accumcl/frame_writer.hpp"
#include "accumcl/frames.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/integrator.hpp"
#include "accumcl/integrator_kind.hpp"
#include "accumcl/rasterizer.hpp"
#include "accumcl/rect.hpp"
#include "accumcl/render_options.hpp"
#include "accumcl/scene.hpp"
#include "accumcl/schedule.hpp"
#include "accumcl/tbuffer.hpp"

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace accumcl {

class Renderer {
 public:
  // Throws InputError when the options contradict each other (a weighted
  // schedule on the T-buffer), when $ACCUMCL_MAX_ALLOC_BYTES is malformed,
  // when a frame does not fit the host's memory, or when not even one row
  // of its buffers fits the device. A frame whose buffers do not fit whole
  // is rendered in bands of rows (bands()).
  Renderer(const Device& device, Scene scene, RenderOptions options);
  ~Renderer();

  const Scene& scene() const { return scene_; }
  const RenderOptions& options() const { return options_; }
  const AccumConfig& config() const { return config_; }
  const std::vector<SpatialSample>& spatial_pattern() const { return pattern_; }
  // The bands a frame is rendered in, top to bottom (accumcl/bands.hpp):
  // one, the whole frame, when its buffers fit.
  const std::vector<Rect>& bands() const { return bands_; }

  // The schedule of output frame `frame` (the filter centred at t = frame).
  Schedule schedule(std::int64_t frame) const;
  // The passes frame `frame` is drawn with: its schedule, or none for a
  // kind that draws no passes (--integrate exact).
  std::optional<Schedule> drawn_schedule(std::int64_t frame) const;
  // Renders one frame. The result has config().channels channels.
  Image render(std::int64_t frame);
  // Passes of the last frame rendered (each point-samples every pixel
  // spatial_pattern().size() times).
  std::int64_t last_passes() const { return integrator_->last_stats().passes; }

  // --split passes (docs/cluster.md). check_split throws InputError naming
  // what cannot be split: exact integration, the T-buffer, and the formats
  // check_accum_split refuses. accumulate_part cuts the frame's schedule of
  // N passes into `parts` contiguous blocks (block p: passes
  // [floor(p·N/parts), floor((p+1)·N/parts))) and accumulates block `part`
  // alone from CLEAR 0, without RETURN: the buffer's raw storage
  // (AccumBuffer::download_accum_raw). return_parts adds the blocks up in the
  // order given (add_accum_raw) and RETURNs 1: the frame, as render() would
  // give it with one block.
  void check_split() const;
  std::vector<std::uint8_t> accumulate_part(std::int64_t frame, int part, int parts);
  Image return_parts(const std::vector<std::vector<std::uint8_t>>& parts);

  // For benchmarks: enqueue one frame without reading it back; finish() waits.
  void enqueue(std::int64_t frame) { integrator_->enqueue(frame); }
  void finish() const;
  // The kind of integrator the options selected.
  const IntegratorKind& kind() const { return *kind_; }
  // The rasterizer with the last frame's passes (benchmarks run its kernels);
  // null for a kind without one (--integrate exact).
  const Rasterizer* rasterizer() const { return dynamic_cast<const Rasterizer*>(inner_->pass_renderer()); }
  // The integrator (over the bands, when there are several).
  const Integrator& integrator() const { return *integrator_; }
  // The adaptive integrator with --samples auto, else null.
  const AdaptiveIntegrator* adaptive() const { return dynamic_cast<const AdaptiveIntegrator*>(inner_.get()); }
  void set_pass_progress(PassProgress progress) { integrator_->set_pass_progress(std::move(progress)); }

 private:
  const Device& device_;
  RenderOptions options_;
  const IntegratorKind* kind_;
  AccumConfig config_;
  std::vector<SpatialSample> pattern_;
  Scene scene_;
  std::unique_ptr<Integrator> inner_;  // the kind's integrator, one band's size
  std::vector<Rect> bands_;
  std::unique_ptr<BandedIntegrator> banded_;  // over inner_, when there are several bands
  Integrator* integrator_ = nullptr;  // banded_ or inner_
  void split_bands(int rows);  // sets bands_, banded_ and integrator_
};

// Where render_frames sends its frames.
struct FrameSink {
  // Receives frame k (in order, on the calling thread); may throw to stop.
  // A sink that writes in the background pushes the frame to `writer`.
  std::function<void(std::int64_t, Image&&)> store;
  // The writer store() pushes to, if any (accumcl/frame_writer.hpp):
  // render_frames waits for it before it returns, also when a frame fails
  // (the frames rendered before are written), and reports its times.
  FrameWriter* writer = nullptr;
  // Called before each frame and at the end with (done, total); may be empty.
  std::function<void(std::int64_t, std::int64_t)> progress;
  // True for a frame not to render (already on disk: --skip-existing); may be empty.
  std::function<bool(std::int64_t)> skip;
  // Within a frame of more than kPassChunk passes (multi-pass): (frames done,
  // total, passes done in this frame, its passes); may be empty.
  std::function<void(std::int64_t, std::int64_t, std::int64_t, std::int64_t)> passes;
};

// Renders frames range.first..range.last in order into `sink`: the frame loop
// of `accumcl render`, for any driver (the command, a study, MPI ranks).
// The stats' times: seconds the whole loop, render_seconds in
// Renderer::render, write_seconds and write_wait_seconds the writer's (the
// time in store() for a sink without one).
RenderStats render_frames(Renderer& renderer, const FrameRange& range, const FrameSink& sink);

}  // namespace accumcl
