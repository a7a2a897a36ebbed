// Sample schedules: the passes (t_i, w_i, dx_i, dy_i, lu_i, lv_i) of one
// frame, from a temporal filter, or replayed from a CSV table. Pure maths, no
// OpenCL. Formulas, point sets and how the random numbers are keyed:
// docs/schedules.md.
#pragma once

#include "accumcl/filter.hpp"

#include <array>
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

struct Pass {
  double t = 0;       // time offset from the frame centre, in frames
  double weight = 0;  // w_i
  double dx = 0;      // spatial offset in pixels (0 unless joint or a table)
  double dy = 0;
  double lu = 0;      // lens offset on the unit disk (3D scenes' depth of field; 0 without)
  double lv = 0;
};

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
  // Draw a lens offset (lu, lv) on the unit disk for each pass (3D scenes
  // whose camera has an aperture; the Renderer sets it from the scene): the
  // concentric map of two more dimensions of the same points, after t (and
  // x, y with joint), so the other coordinates are those drawn without it.
  bool lens = false;
  // A table of passes (--schedule FILE, load_schedule_csv): make_schedule
  // returns it as it is for every frame, and the options above are unused
  // (the Renderer still reads joint and spatial for its per-pixel pattern).
  std::shared_ptr<const std::vector<Pass>> table;
};

// A rolling shutter of readout time `readout` (frames, --rolling-shutter D):
// row y of a frame `height` rows high is exposed D ((y + 1/2)/height - 1/2)
// frames after each pass's time (top rows first; 0 in the middle). Every
// path computes a row's time with this, in double (kernels/exact.cl repeats
// the same arithmetic).
inline double rolling_shutter_shift(double readout, int y, int height) {
  return readout * ((static_cast<double>(y) + 0.5) / static_cast<double>(height) - 0.5);
}

// The largest --samples accepted (N passes take 48 bytes each).
inline constexpr std::int64_t kMaxSamples = 10'000'000;

struct Schedule {
  std::vector<Pass> passes;
  std::vector<std::string> notes;  // e.g. "comb: one pass, --samples ignored"
};

// The schedule of output frame `frame`. Random draws are keyed by
// (seed, frame, pass, dimension), so it does not depend on other frames.
// Throws InputError for N < 1 or an inconsistent option set.
Schedule make_schedule(const Filter& filter, const ScheduleOptions& options, std::int64_t frame);

// Shirley and Chiu's concentric map of the unit square onto the unit disk
// (1997): a = 2u - 1, b = 2v - 1; where |a| > |b|, r = a and phi = (pi/4) b/a,
// else r = b and phi = pi/2 - (pi/4) a/b; the point is r (cos phi, sin phi)
// ((0, 0) for a = b = 0). It takes each square ring max(|a|, |b|) in [r0, r1)
// onto the disk's ring of those radii, and preserves area up to the factor
// pi/4, so stratified (u, v) stay stratified on the disk.
std::array<double, 2> concentric_disk(double u, double v);

// The CSV that `accumcl schedule` prints: the header index,t,weight,dx,dy
// (and ,lu,lv where `lens`), then one row per pass, each number with 17
// significant digits (it reads back to the same double).
std::string schedule_csv(const Schedule& s, bool lens);

// A table of passes from a CSV file (--schedule FILE): a header naming the
// columns, in any order, from index, t, weight, dx, dy (all required), lu,
// lv (both or neither; 0 without), nothing else; then one row per pass with
// index 0, 1, ... N-1 in order. Throws InputError with one line naming the
// file, the row (the file's line number, the header being row 1) and the
// column: a missing or unknown column, a field that is not a finite number,
// |t| > kMaxShutterOffset frames, |dx|, |dy| > kMaxFilterRadius pixels, a
// lens offset outside the unit disk, no rows or more than kMaxSamples.
std::vector<Pass> load_schedule_csv(const std::string& path);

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
