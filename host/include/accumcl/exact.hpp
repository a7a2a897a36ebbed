// Exact temporal integration (`render --integrate exact`): the N = infinity
// limit of every schedule. At a spatial sample the scene's colour is
// piecewise constant in time, so the filtered value is the finite sum
//   I(p) = sum_j L_j (F(b_j) - F(a_j))
// over the intervals between the times an edge sweeps across p, F the
// filter's signed CDF (Filter::cdf, here as tabulate_cdf's piecewise
// polynomial). The arithmetic is kernels/exact_sample.h, compiled by the
// kernel (kernels/exact.cl, double precision: cl_khr_fp64) and by the C++
// reference below. docs/render.md, "Exact integration".
#pragma once

#include "accumcl/device.hpp"
#include "accumcl/filter.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/integrator.hpp"
#include "accumcl/object_records.h"
#include "accumcl/rasterizer.hpp"
#include "accumcl/rect.hpp"
#include "accumcl/scene.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <optional>
#include <vector>

namespace accumcl {

// Bracket visits the crossing search may spend on one spatial sample before
// it gives up (the render then fails with InputError naming the object).
inline constexpr std::int64_t kExactBudget = 4'000'000;

// The scene as exact integration reads it (ExactScene: accumcl/objects/object.hpp),
// its clock at `frame`: each object's position, velocity, angle and turn rate
// those at t = frame (a fence that does not turn reduced to its phase), so
// that times count from the frame and are as fine at frame 10^10 as at 0.
// Frame 0 packs the scene's own numbers.
ExactScene pack_exact_scene(const Scene& scene, std::int64_t frame = 0);

// One frame's exact integration: the filter centred on frame + offset.
struct ExactFrameSpec {
  std::int64_t frame = 0;
  double shutter_offset = 0;
  // A rolling shutter's readout time D in frames: row y's window and centre
  // move by D ((y + 1/2)/height - 1/2) (kernels/exact.cl); 0: a global shutter.
  double rolling_shutter = 0;
};

// What a frame cost: segments summed per spatial sample.
struct ExactStats {
  double mean_events = 0;
  std::int64_t max_events = 0;
  // 1 + index of an object whose crossing search ran out of budget; 0 if none.
  int overflow_object = 0;
};

// Pixels integrated one by one (ExactIntegrator::render_pixels): their
// values, `channels` each in the order asked, and the segments summed over
// each one's spatial samples.
struct ExactPixels {
  std::vector<double> values;
  std::vector<cl_int> events;
};

// The C++ reference: every pixel's samples of `pattern`, in double,
// `channels` values per pixel (interleaved; a 4th channel is 1). With a
// `region`, only that rectangle of the frame (frame pixels), row-major from
// its corner, each pixel computed at its frame coordinates (a tile).
std::vector<double> reference_exact(const Scene& scene, const Filter& filter,
                                    const std::vector<SpatialSample>& pattern,
                                    const ExactFrameSpec& spec, int channels,
                                    ExactStats* stats = nullptr,
                                    std::optional<Rect> region = std::nullopt);

// The event times exact_sample's sweep finds at point (x, y) in [t0, t1]
// (absolute frames), in order: the ends of the segments exact integration
// sums, t1 last. For tests of the solvers.
std::vector<double> reference_exact_events(const Scene& scene, double x, double y, double t0,
                                           double t1);

// The same on the device.
class ExactIntegrator final : public Integrator {
 public:
  // Throws InputError when the device has no double precision (naming it)
  // or cannot hold the buffers. `rows`: the buffers' rows (a band of a
  // frame in bands, accumcl/bands.hpp); 0 for the scene's height. The scene
  // must outlive the integrator (the Renderer owns both).
  ExactIntegrator(const Device& device, const Scene& scene, std::shared_ptr<const Filter> filter,
                  const std::vector<SpatialSample>& pattern, double shutter_offset, int channels,
                  double rolling_shutter = 0, int rows = 0);

  void enqueue(std::int64_t frame) override;
  Image download() const override;
  RenderStats last_stats() const override;
  // The rectangle enqueue() computes (whole rows of at most `rows` rows;
  // the whole frame at first); std::invalid_argument when it does not fit.
  void set_region(const Rect& region) override;
  // The last frame (its region) in double (width*rows*channels, the region
  // first, row-major), and its statistics.
  std::vector<double> download_exact() const;
  // Frame `frame` at the listed frame pixels only (x, y), whatever the
  // region (--samples auto's exact tiles and probes); exact_stats() then
  // covers them. std::invalid_argument for a pixel outside the frame.
  ExactPixels render_pixels(std::int64_t frame, std::span<const std::array<int, 2>> pixels);
  // The same over whole tiles of tile_size px (tile k's top-left pixel is
  // ((k % cols) tile_size, (k / cols) tile_size)): tile_size^2 entries per
  // tile in the order given, row-major within a tile; an entry past the
  // frame's edge holds no value (its events 0).
  ExactPixels render_tiles(std::int64_t frame, std::span<const std::int32_t> tiles, int tile_size, int cols);
  const ExactStats& exact_stats() const { return stats_; }
  int pattern_size() const { return pattern_size_; }

  static std::vector<std::string> kernel_files();

 private:
  const Device& device_;
  std::shared_ptr<const Filter> filter_;
  double offset_ = 0, rolling_ = 0;
  int width_ = 0, height_ = 0, channels_ = 0, pattern_size_ = 0;
  int rows_ = 0;  // of the buffers
  Rect region_;
  double background_[3] = {0, 0, 0};
  // The scene (which must outlive the integrator), packed on the host too
  // for the probe of each frame before the device works it: its objects at
  // packed_frame_, its points and texels (which no frame changes).
  const Scene& source_;
  ExactScene scene_;
  std::int64_t packed_frame_ = 0;
  // The frame and region the host's probe last passed.
  bool probed_ = false;
  std::int64_t probed_frame_ = 0;
  Rect probed_region_;
  PiecewisePolynomial cdf_;
  std::vector<double> flat_pattern_;
  int num_objects_ = 0;
  int cdf_pieces_ = 0;
  cl::Program program_;
  cl::Kernel kernel_;
  cl::Buffer objects_, points_, texels_, pattern_, knots_, coeffs_, out_, events_sum_,
      events_max_, overflow_;
  ExactStats stats_;
  std::vector<const char*> type_names_;  // of the objects, for messages
  // render_pixels' kernel and buffers, made on first use.
  cl::Kernel list_kernel_, tile_kernel_;
  cl::Buffer list_pixels_, list_out_, list_sum_, list_max_;
  std::size_t list_capacity_ = 0;
  void pack_frame(std::int64_t frame);
  void reserve_list(std::size_t n);
  ExactPixels read_list(std::size_t n);
  int set_scene_args(cl::Kernel& k, std::int64_t frame);
  void read_events(const cl::Buffer& sum_buf, const cl::Buffer& max_buf, std::size_t n,
                   std::vector<cl_int>& sum, std::vector<cl_int>& most);
};

}  // namespace accumcl
