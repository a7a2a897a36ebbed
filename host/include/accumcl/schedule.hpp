// Sample schedules: the passes (t_i, w_i, dx_i, dy_i) of one frame, from a
// temporal filter. Pure maths, no OpenCL. Formulas, point sets and how the
// random numbers are keyed: docs/schedules.md.
#pragma once

#include "accumcl/filter.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace accumcl {

enum class Weighting { Weighted, Importance };
enum class PointSet { Grid, Jitter, Random, Sobol };
enum class Normalize { Sum, Exact };
enum class Scramble { Owen, DigitalShift };  // for PointSet::Sobol

// The paper's spatial filter: Gaussian, sigma = 1 px, radius 3 px (--spatial's
// default for the schedule's --joint offsets and the renderer's pattern).
inline constexpr const char* kDefaultSpatialFilter = "gaussian:sigma=1";

struct ScheduleOptions {
  std::int64_t samples = 1;  // N >= 1
  Weighting weighting = Weighting::Weighted;
  PointSet points = PointSet::Grid;
  Scramble scramble = Scramble::Owen;
  std::uint64_t seed = 0;
  Normalize normalize = Normalize::Sum;
  // Draw (t, x, y) jointly: each pass carries its own spatial offset (dx, dy)
  // drawn from `spatial` (radius in pixels); the rasterizer then point-samples.
  bool joint = false;
  std::shared_ptr<const Filter> spatial;
  // Added to every t_i (frames): --shutter-offset; e.g. 0.5 with box:width=1
  // gives a shutter that opens at the frame time instead of centred on it.
  double shutter_offset = 0;
};

// A rolling shutter of readout time `readout` (frames, --rolling-shutter D):
// row y of a frame `height` rows high is exposed D ((y + 1/2)/height - 1/2)
// frames after each pass's time (top rows first; 0 in the middle). Every
// path computes a row's time with this, in double (kernels/exact.cl repeats
// the same arithmetic).
inline double rolling_shutter_shift(double readout, int y, int height) {
  return readout * ((static_cast<double>(y) + 0.5) / static_cast<double>(height) - 0.5);
}

// The largest --samples accepted (N passes take 32 bytes each).
inline constexpr std::int64_t kMaxSamples = 10'000'000;

struct Pass {
  double t = 0;       // time offset from the frame centre, in frames
  double weight = 0;  // w_i
  double dx = 0;      // spatial offset in pixels (0 unless joint)
  double dy = 0;
  double lu = 0;      // lens offset on the unit disk (3D scenes' depth of field; 0 without)
  double lv = 0;
};

struct Schedule {
  std::vector<Pass> passes;
  std::vector<std::string> notes;  // e.g. "comb: one pass, --samples ignored"
};

// The schedule of output frame `frame`. Random draws are keyed by
// (seed, frame, pass, dimension), so it does not depend on other frames.
// Throws InputError for N < 1 or an inconsistent option set.
Schedule make_schedule(const Filter& filter, const ScheduleOptions& options, std::int64_t frame);

// Parsers for the command-line words; throw InputError naming the word.
Weighting parse_weighting(std::string_view s);
PointSet parse_points(std::string_view s);
Normalize parse_normalize(std::string_view s);
Scramble parse_scramble(std::string_view s);
std::string to_string(Weighting w);
std::string to_string(PointSet p);
std::string to_string(Normalize n);
std::string to_string(Scramble s);

}  // namespace accumcl
