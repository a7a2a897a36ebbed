// --samples auto[:TOL]: progressive, nested refinement per tile. A speed
// mode, not a hardware emulation (hardware applies one schedule to every
// pixel): each 16 x 16 tile takes as many passes of one nested point set as
// it needs to meet a tolerance. docs/render.md, "--samples auto".
//
// The point set is scrambled Sobol' in natural order (accumcl/sobol.hpp), so
// the first N passes of the frame's schedule are the schedule of --samples N
// --points sobol for every N: refining a tile from N to 2N passes adds
// passes [N, 2N) to its sum. Weights are the schedule's (importance: equal
// weights of the filter's sign; weighted: h(t_i)), accumulated in fp64 from
// an fp32 colour buffer, and a tile's estimate after N passes is
// sum_{i<N} w_i c_i / sum_{i<N} w_i (the normalisation of --normalize sum).
//
// Rounds: every active tile (tile_bounds: a moving object can touch it)
// draws passes [0, N0), then [N0, 2 N0), ...; after each doubling a tile's
// error estimate is the largest |E(2N) - E(N)| over its pixels and
// channels, and the tile stops at 2N when that is at most TOL, or when 2N
// reaches --max-samples (the cap; the last step is clipped to it). A still
// tile (no moving object touches it) takes one pass.
//
// With exact integration at hand (an ExactIntegrator: a 2D scene on a device
// with double precision) each active tile first gets a cheap look: exact
// integration at kProbePixels of its pixels, whose events per sample E
// predict what integrating the tile exactly costs, about
// kExactPassesPerEvent * (1 + E) passes' worth (measured: docs/render.md,
// "--samples auto"). A tile whose exact cost is at most the passes TOL is
// predicted to take (sqrt(E - 1) / TOL, at least the kFirstPasses * 2 of the
// first error estimate, at most the cap) is integrated exactly.
// The others refine by passes as above, with two more rules: a tile stops
// only when its estimate at the probe pixels is also within TOL of their
// exact values (a point set whose N and 2N passes agree on a wrong value,
// as a grid on an aliased fence does, does not stop it), and a tile whose
// predicted remaining passes (the 1/N error of its last step) cost more
// than its exact integration switches to it.
#pragma once

#include "accumcl/accum_buffer.hpp"
#include "accumcl/exact.hpp"
#include "accumcl/filter.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/integrator.hpp"
#include "accumcl/pass_renderer.hpp"
#include "accumcl/schedule.hpp"
#include "accumcl/tile_bounds.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string_view>
#include <vector>

namespace accumcl {

// About half an 8-bit step.
inline constexpr double kDefaultTolerance = 1.0 / 512;
inline constexpr std::int64_t kDefaultMaxSamples = 4096;
// --max-samples takes 2 .. 2^20 (at least one doubling to estimate from).
inline constexpr std::int64_t kMaxAutoSamples = std::int64_t{1} << 20;
// Passes of the first round (fewer when --max-samples is below 32).
inline constexpr std::int64_t kFirstPasses = 16;
// The probe: exact integration at this many pixels of each active tile.
inline constexpr int kProbePixels = 4;
// What one segment per spatial sample costs exact integration, in passes of
// the same tile (measured on the star, the wheel and the fence:
// docs/render.md, "--samples auto").
inline constexpr double kExactPassesPerEvent = 4.0;

// How a tile of a --samples auto frame was integrated.
enum class TileChoice : std::uint8_t { Still = 0, Passes = 1, Exact = 2 };

struct AutoSamples {
  double tolerance = kDefaultTolerance;   // in colour units, 0 < TOL <= 1
  std::int64_t max_samples = kDefaultMaxSamples;
  // Let tiles choose exact integration where it applies (the command's
  // `--integrate passes`, given with --samples auto, turns it off).
  bool exact = true;
};

// True for the words --samples auto takes ("auto" or "auto:..."), which
// parse_auto_samples then checks.
bool is_auto_samples(std::string_view word);
// "auto" or "auto:TOL", TOL a number or a fraction A/B (1/512) with
// 0 < TOL <= 1; InputError naming the word otherwise. max_samples is left
// at its default.
AutoSamples parse_auto_samples(std::string_view word);
// Throws InputError unless 2 <= n <= kMaxAutoSamples.
void check_max_samples(std::int64_t n);

// The pass counts a tile moves through: N0 = min(kFirstPasses, max/2), then
// doubling, the last clipped to `max` (max >= 2). {1} when max is 1 (the comb).
std::vector<std::int64_t> refinement_levels(std::int64_t max);

class AdaptiveIntegrator final : public Integrator {
 public:
  using ScheduleOf = PassIntegrator::ScheduleOf;
  // `schedule` gives each frame's schedule of max_samples passes (Sobol'
  // points, any weighting); `buffer` must be fp64 accumulation of an fp32
  // colour buffer (std::invalid_argument otherwise). Both must outlive it.
  // `exact` (may be null: passes only) integrates the tiles that choose it.
  AdaptiveIntegrator(std::unique_ptr<PassRenderer> rasterizer, std::unique_ptr<AccumBuffer> buffer,
                     ScheduleOf schedule, AutoSamples samples,
                     std::unique_ptr<ExactIntegrator> exact = nullptr);

  void enqueue(std::int64_t frame) override;
  Image download() const override { return image_; }
  RenderStats last_stats() const override { return stats_; }
  // The whole frame only (the Renderer refuses --samples auto where a frame
  // needs bands): std::invalid_argument for any other rectangle.
  void set_region(const Rect& region) override;

  const AutoSamples& samples() const { return samples_; }
  // The last frame's passes per tile (tile k = row * cols + col, tiles of
  // kTileSize px), and as a frame-sized one-channel image holding at each
  // pixel the passes of its tile (what render --verbose writes beside the
  // frame). last_stats().tiles sums them up.
  const std::vector<std::int64_t>& tile_passes() const { return tile_passes_; }
  Image tile_pass_image() const;
  // The last frame's choice per tile (TileChoice), and as a frame-sized
  // one-channel image (0 still, 1 passes, 2 exact: --verbose's "choice").
  const std::vector<TileChoice>& tile_choices() const { return tile_choice_; }
  Image tile_choice_image() const;
  std::vector<Image> side_images() const override { return {tile_pass_image(), tile_choice_image()}; }
  bool has_exact() const { return exact_ != nullptr; }
  const PassRenderer* pass_renderer() const override { return &rasterizer_; }

 private:
  std::unique_ptr<PassRenderer> own_rasterizer_;
  std::unique_ptr<AccumBuffer> own_buffer_;
  PassRenderer& rasterizer_;
  AccumBuffer& buffer_;
  ScheduleOf schedule_;
  AutoSamples samples_;
  int cols_ = 0, rows_ = 0;
  std::vector<std::int64_t> tile_passes_;
  std::vector<TileChoice> tile_choice_;
  std::unique_ptr<ExactIntegrator> exact_;
  // The probes of the frame's active tiles: per tile, its entries of
  // probe_pixels_ are [probe_first_[k], probe_first_[k + 1]) (none for a
  // tile not probed); their exact values (channels each) and the exact cost
  // of each tile in passes.
  std::vector<std::array<int, 2>> probe_pixels_;
  std::vector<std::int32_t> probe_first_;
  std::vector<double> probe_values_;
  std::vector<double> exact_cost_;
  RenderStats stats_;
  Image image_;
  cl::Buffer tile_list_;
  std::size_t tile_list_capacity_ = 0;
  TileSet upload_tiles(const std::vector<std::int32_t>& tiles);
  template <class F>
  Image per_tile_image(F&& value) const;
  // enqueue()'s steps.
  template <class F>
  void for_elements(const TileBounds& b, std::int32_t tile, F&& f) const;  // f(element) of each of its elements
  void draw_still(std::int64_t frame, const Pass& first, const std::vector<std::int32_t>& still,
                  std::vector<double>& weight);
  std::vector<std::int32_t> probe(std::int64_t frame, const TileBounds& b, std::vector<std::int32_t>& active);
  double probe_error(std::int32_t tile, const std::vector<double>& acc, double wn) const;
  void integrate_exact(std::int64_t frame, const TileBounds& b, const std::vector<std::int32_t>& tiles,
                       std::vector<double>& acc, std::vector<double>& weight);
  std::vector<double> refine(std::int64_t frame, std::span<const Pass> passes, const std::vector<double>& W,
                             const TileBounds& b, std::vector<std::int32_t> active, std::vector<double>& weight,
                             std::vector<std::int32_t>& to_exact);
  void count_capped(std::int32_t tile, const TileBounds& b);
  void finish_frame(const std::vector<double>& acc, const std::vector<double>& weight, const TileBounds& b);
};

}  // namespace accumcl
