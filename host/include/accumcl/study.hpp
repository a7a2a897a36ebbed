// The speed-accuracy study behind `accumcl study` (docs/study.md): sweeps
// render settings (filter x weighting x points x N x hardware x accumulation
// format x seed) over a scene's frames, and measures each run's error against
// a reference (the exact integration of accumcl/exact.hpp where the scene
// allows it, else a high-N fp64 Sobol' render) and its time per frame.
//
// The metric functions are pure; run_study drives the renderer.
#pragma once

#include "accumcl/accum_buffer.hpp"
#include "accumcl/device.hpp"
#include "accumcl/filter.hpp"
#include "accumcl/frames.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/renderer.hpp"
#include "accumcl/scene.hpp"
#include "accumcl/schedule.hpp"

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace accumcl::study {

// --- metrics ----------------------------------------------------------------

// Over every pixel and channel, in linear float values.
struct ErrorMetrics {
  double rmse = 0;
  double psnr = 0;     // 20 log10(1 / rmse); +infinity when rmse is 0
  double max_abs = 0;
};
// InputError when the images differ in size or channels.
ErrorMetrics compare(const Image& image, const Image& reference);
double psnr_from_rmse(double rmse);

// The error of K seeds' images of one setting split into
//   bias   = RMS over elements of (mean over seeds - reference),
//   spread = RMS over elements of the standard deviation across seeds
//            (population, 1/K), so that bias^2 + spread^2 is the mean over
//            seeds of rmse^2.
// One image gives spread 0 and bias = its rmse.
struct BiasSpread {
  double bias = 0;
  double spread = 0;
};
BiasSpread bias_spread(const std::vector<Image>& seeds, const Image& reference);

// The fence's fundamental in `image`: the complex coefficient
//   C = (2 / W) sum_x row(x) exp(-2 pi i x / period), x at pixel centres,
// of the middle row, channel 0. `fundamental_contrast` projects it on the
// still fence's coefficient: Re(C conj(C_still)) / |C_still|^2, 1 for the
// still fence, negative where motion blur reverses the pattern.
struct Phasor {
  double re = 0, im = 0;
};
Phasor fence_fundamental(const Image& image, double period);
double fundamental_contrast(const Phasor& c, const Phasor& still);

// --- what to sweep ----------------------------------------------------------

// Splits a --filters list: commas separate items; an item of the form
// key=value (no colon) continues the previous item's parameters, so
// "box:width=0.5,gaussian,mitchell:b=0.3,c=0.35" is three specs.
// InputError for an empty item or a key=value with nothing before it.
std::vector<std::string> split_filter_list(std::string_view list);
// Splits a plain comma-separated list; InputError for an empty item.
std::vector<std::string> split_list(std::string_view list, const std::string& option);

struct Setting {
  std::shared_ptr<const Filter> filter;
  Weighting weighting = Weighting::Weighted;
  PointSet points = PointSet::Grid;
  std::int64_t samples = 1;
  Hardware hardware;
  AccumFormat accum = AccumFormat::Fp32;
  // jitter, random and sobol draw random numbers: each setting runs once per seed.
  bool random() const { return points != PointSet::Grid; }
};

struct Plan {
  std::string scene_path;
  std::string scene_name;  // the file's stem: the CSV's scene column
  FrameRange frames;
  std::vector<std::shared_ptr<const Filter>> filters;
  std::vector<Weighting> weightings{Weighting::Weighted, Weighting::Importance};
  std::vector<PointSet> points{PointSet::Grid, PointSet::Jitter, PointSet::Random, PointSet::Sobol};
  std::vector<std::int64_t> samples{1, 2, 4, 8, 16, 32, 64, 128, 256};
  std::vector<Hardware> hardware;  // default: accum, tbuffer:2, tbuffer:4, tbuffer:8
  std::vector<AccumFormat> accum{AccumFormat::Fp32};
  int seeds = 3;    // K, for the random point sets
  int repeats = 3;  // timing repeats per run
  std::shared_ptr<const Filter> spatial;  // null: kDefaultSpatialFilter
  int spatial_samples = 1;
  double shutter_offset = 0;
  bool fused = true;  // --path fused (default) or multipass
};

std::vector<Hardware> default_hardware();

// Every setting of the plan that its hardware can run: T-buffer settings only
// where N = M and the weighting is importance, and only for filters without
// negative lobes (the T-buffer averages, it cannot subtract). `skipped`
// receives one line per (filter, hardware) left out for its lobes.
std::vector<Setting> enumerate_settings(const Plan& plan, std::vector<std::string>* skipped = nullptr);

// --- results ----------------------------------------------------------------

// One run: a setting at one frame and one seed.
struct Row {
  std::string scene;
  std::int64_t frame = 0;
  std::string filter;  // the canonical spec
  std::string weighting, points;
  std::int64_t samples = 0;
  std::string hardware, accum;
  std::optional<std::uint64_t> seed;  // empty for deterministic settings
  ErrorMetrics error;
  double seconds_median = 0, seconds_min = 0, seconds_max = 0;
  std::string reference;  // "exact" or "sobol:N=...,fp64"
  // Of the setting at this frame, over its seeds (the same on each seed's row).
  double bias = 0, spread = 0;
  // Fence scenes: the fundamental's signed contrast (fundamental_contrast)
  // of this run and of the reference; NaN (empty in the CSV) otherwise.
  double contrast = 0, contrast_reference = 0;
  std::string path;  // fused or multipass
  int spatial_samples = 1;
  std::string reference_key;  // the cached reference's key
};

// The CSV header and one line per row (no newline), and the parser that
// reads them back. A line's last field, `check`, is the 64-bit FNV-1a hash
// (16 hex digits) of the text before it, so the parser gives nullopt for a
// line cut anywhere (inside its last field too) or altered.
const std::vector<std::string>& csv_columns();
std::string csv_header();
std::string csv_line(const Row& row);
std::optional<Row> parse_csv_line(const std::string& line);

// The identity of a run, for resuming: every column that says what ran.
std::string run_key(const Row& row);

// --- the runner -------------------------------------------------------------

// The processes a study is spread over (accumcl study under MPI,
// docs/cluster.md). The library knows nothing of MPI: the command fills
// these in. With size 1 (the default) the study runs in this process alone.
//
// With size R > 1 every rank calls run_study with the same plan and
// directory. The references are computed rank by rank (reference i on rank
// i mod R) into DIR/reference/ and then read back from there by every rank;
// the settings to run go out in rounds of R, the j-th on rank j mod R, and
// at the end of each round rank 0 appends the round's rows to results.csv in
// sweep order, so that resuming works as in one process. Only rank 0 writes
// results.csv and summary.csv and receives the rows in the Outcome.
struct Ranks {
  int rank = 0, size = 1;
  // Runs f() on every rank and agrees on the outcome: when f threw on any
  // rank, every rank throws (size > 1 only).
  std::function<void(const std::function<void()>&)> step;
  // Collective: rank 0 receives every rank's text in rank order, the other
  // ranks an empty list (size > 1 only).
  std::function<std::vector<std::string>(const std::string&)> gather;
};

struct Callbacks {
  // Progress in passes rendered (done, total), after each run; may be empty.
  std::function<void(double, double)> progress;
  // One line of information ("reference for frame 3: exact (cached)").
  std::function<void(const std::string&)> info;
  Ranks ranks;
};

struct Outcome {
  std::int64_t settings = 0;  // enumerate_settings(plan).size()
  std::vector<Row> rows;   // every run of the plan, in sweep order
  std::int64_t reused = 0;  // runs found in results.csv
  std::int64_t computed = 0;
  std::vector<std::string> skipped;
  // DIR's lock (DIR/study.lock, rank 0), held while this outcome lives, so
  // that what the caller does next in DIR (the plots) is inside it too; a
  // second run_study into DIR meanwhile, in this process or another, is
  // refused.
  std::shared_ptr<const void> lock;
};

// Runs the plan into `dir`: DIR/results.csv (appended one setting at a time,
// so an interrupted study resumes from the settings already there),
// DIR/summary.csv (rewritten at the end), DIR/reference/ (the cached
// references, keyed by the contents of every file they read and checked
// against their checksums, docs/study.md "The cache"). Holds DIR/study.lock
// (Outcome::lock) from before its first write. Throws InputError for a plan
// with no settings, a DIR another study holds or that cannot be written,
// IoError when a write fails (with its reason).
Outcome run_study(const Device& device, const Plan& plan, const std::string& dir,
                  const Callbacks& callbacks = {});

// One row per setting over its frames and seeds: the mean of the runs' rmse,
// bias and spread as RMS over frames, the median of the runs' median seconds.
struct SummaryRow {
  std::string scene, filter, weighting, points, hardware, accum;
  std::int64_t samples = 0;
  int seeds = 0, frames = 0;
  double rmse_mean = 0, rmse_min = 0, rmse_max = 0, psnr = 0, max_abs = 0;
  double bias = 0, spread = 0, seconds = 0, contrast_error = 0;
  std::string reference;
};
std::vector<SummaryRow> summarize(const std::vector<Row>& rows);
void write_summary(const std::string& path, const std::vector<SummaryRow>& rows);

}  // namespace accumcl::study
