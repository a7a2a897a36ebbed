// `accumcl study`: the metric functions against images with known answers,
// the sweep's lists and settings, the CSV, and the runner end to end (rows,
// convergence, a still scene, the reference cache, resume, bad input).
#include "accumcl/study.hpp"

#include "accumcl/error.hpp"

#include "cli_runner.hpp"

#include <gtest/gtest.h>

#include <stdlib.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

namespace accumcl {
namespace {

namespace fs = std::filesystem;
using testing::run_cli;
using testing::slurp;
using testing::temp_dir;

Image constant(int w, int h, int c, float v) { return Image(w, h, c, v); }

// --- metrics ----------------------------------------------------------------

TEST(StudyMetrics, SinusoidOfKnownAmplitude) {
  // v(x) = A sin(2 pi x / 8) over whole periods: RMS A / sqrt(2); x = 2 is a peak.
  const double a = 0.25;
  Image img(64, 3, 1), ref = constant(64, 3, 1, 0.0f);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 64; ++x) img.at(x, y, 0) = float(a * std::sin(2 * M_PI * x / 8.0));
  const study::ErrorMetrics m = study::compare(img, ref);
  EXPECT_NEAR(m.rmse, a / std::sqrt(2.0), 1e-7);
  EXPECT_NEAR(m.max_abs, a, 1e-7);
  EXPECT_NEAR(m.psnr, 20 * std::log10(std::sqrt(2.0) / a), 1e-5);
}

TEST(StudyMetrics, EqualImagesHaveNoError) {
  Image img(5, 4, 3);
  for (std::size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = float(i % 7) / 7.0f;
  const study::ErrorMetrics m = study::compare(img, img);
  EXPECT_EQ(m.rmse, 0.0);
  EXPECT_EQ(m.max_abs, 0.0);
  EXPECT_TRUE(std::isinf(m.psnr) && m.psnr > 0);
  EXPECT_THROW(study::compare(img, Image(5, 4, 1)), InputError);
}

TEST(StudyMetrics, TwoSeedsWithKnownBiasAndSpread) {
  const Image ref = constant(6, 5, 3, 0.5f);
  // Symmetric about the reference: no bias, spread d.
  {
    const float d = 0.125f;
    const study::BiasSpread s =
        study::bias_spread({constant(6, 5, 3, 0.5f + d), constant(6, 5, 3, 0.5f - d)}, ref);
    EXPECT_NEAR(s.bias, 0.0, 1e-12);
    EXPECT_NEAR(s.spread, d, 1e-12);
  }
  // a and b: bias |(a + b)/2 - r|, spread |a - b| / 2, and bias^2 + spread^2
  // is the mean of the two squared errors.
  {
    const float a = 0.75f, b = 0.625f;
    const Image ia = constant(6, 5, 3, a), ib = constant(6, 5, 3, b);
    const study::BiasSpread s = study::bias_spread({ia, ib}, ref);
    EXPECT_NEAR(s.bias, (a + b) / 2 - 0.5, 1e-12);
    EXPECT_NEAR(s.spread, (a - b) / 2, 1e-12);
    const double ra = study::compare(ia, ref).rmse, rb = study::compare(ib, ref).rmse;
    EXPECT_NEAR(s.bias * s.bias + s.spread * s.spread, (ra * ra + rb * rb) / 2, 1e-12);
  }
  // One image: its rmse is all bias.
  {
    const Image one = constant(6, 5, 3, 0.6f);
    const study::BiasSpread s = study::bias_spread({one}, ref);
    EXPECT_NEAR(s.bias, study::compare(one, ref).rmse, 1e-12);
    EXPECT_EQ(s.spread, 0.0);
  }
}

TEST(StudyMetrics, FenceFundamentalOfACosine) {
  // Middle row c + a cos(2 pi (x + 0.5) / P - phi): C = a exp(-i phi).
  const int w = 96;
  const double period = 12, a = 0.3, phi = 0.7;
  auto image = [&](double amplitude, double phase) {
    Image img(w, 5, 1, 0.0f);
    for (int x = 0; x < w; ++x)
      img.at(x, 2, 0) = float(0.4 + amplitude * std::cos(2 * M_PI * (x + 0.5) / period - phase));
    return img;
  };
  const study::Phasor c = study::fence_fundamental(image(a, phi), period);
  EXPECT_NEAR(c.re, a * std::cos(phi), 1e-6);
  EXPECT_NEAR(c.im, -a * std::sin(phi), 1e-6);
  const study::Phasor still = study::fence_fundamental(image(0.5, phi), period);
  EXPECT_NEAR(study::fundamental_contrast(c, still), a / 0.5, 1e-6);
  // Half a period later the pattern is reversed: contrast -a/0.5.
  const study::Phasor reversed = study::fence_fundamental(image(a, phi + M_PI), period);
  EXPECT_NEAR(study::fundamental_contrast(reversed, still), -a / 0.5, 1e-6);
}

// --- lists and settings ------------------------------------------------------

TEST(StudyLists, KeyValueItemsContinueThePreviousFilter) {
  EXPECT_EQ(study::split_filter_list("box:width=0.5,gaussian,mitchell:b=0.3,c=0.35"),
            (std::vector<std::string>{"box:width=0.5", "gaussian", "mitchell:b=0.3,c=0.35"}));
  EXPECT_EQ(study::split_filter_list("gaussian,sigma=0.25"),
            (std::vector<std::string>{"gaussian:sigma=0.25"}));
  EXPECT_THROW(study::split_filter_list("sigma=1,gaussian"), InputError);
  EXPECT_THROW(study::split_filter_list("box,,gaussian"), InputError);
  EXPECT_THROW(study::split_list("1,2,", "--samples"), InputError);
}

TEST(StudySettings, TBufferRowsOnlyAtNEqualMWithImportanceAndNoNegativeLobes) {
  study::Plan p;
  p.filters = {parse_filter("gaussian"), parse_filter("catmull-rom")};
  p.samples = {1, 2, 4, 8};
  p.points = {PointSet::Grid, PointSet::Sobol};
  p.accum = {AccumFormat::Fp32, AccumFormat::Fp16};
  p.hardware = {parse_hardware("accum"), parse_hardware("tbuffer:4")};
  std::vector<std::string> skipped;
  const auto settings = study::enumerate_settings(p, &skipped);
  // Accumulation buffer: every combination (2 filters x 2 weightings x 2
  // points x 4 N x 2 formats = 64); T-buffer: gaussian only (catmull-rom has
  // negative lobes), importance, N = 4, both point sets, one format = 2.
  EXPECT_EQ(settings.size(), 64u + 2u);
  for (const auto& s : settings)
    if (s.hardware.kind == Hardware::Kind::TBuffer) {
      EXPECT_EQ(s.samples, 4);
      EXPECT_EQ(s.weighting, Weighting::Importance);
      EXPECT_EQ(s.filter->name(), "gaussian");
    }
  ASSERT_EQ(skipped.size(), 1u);
  EXPECT_NE(skipped[0].find("catmull-rom"), std::string::npos);
}

TEST(StudyCsv, RowsRoundTripAndTruncatedLinesAreRejected) {
  study::Row r;
  r.scene = "fence";
  r.frame = -3;
  r.filter = "gaussian:sigma=0.5,radius=1.5";
  r.weighting = "importance";
  r.points = "sobol";
  r.samples = 64;
  r.hardware = "accum";
  r.accum = "fp16";
  r.seed = 7;
  r.error = {0.0123, study::psnr_from_rmse(0.0123), 0.05};
  r.seconds_median = 0.01;
  r.seconds_min = 0.009;
  r.seconds_max = 0.02;
  r.reference = "sobol:N=4096,fp64";
  r.bias = 0.01;
  r.spread = 0.007;
  r.contrast = std::nan("");
  r.contrast_reference = std::nan("");
  r.path = "fused";
  r.spatial_samples = 4;
  r.reference_key = "0123456789abcdef";
  const std::string line = study::csv_line(r);
  const auto back = study::parse_csv_line(line);
  ASSERT_TRUE(back);
  EXPECT_EQ(study::run_key(*back), study::run_key(r));
  EXPECT_EQ(study::csv_line(*back), line);
  EXPECT_FALSE(study::parse_csv_line(line.substr(0, line.size() / 2)));
  EXPECT_FALSE(study::parse_csv_line(line.substr(0, 40)));
  // The header has the documented columns first, in this spelling.
  EXPECT_EQ(study::csv_header().rfind(
                "scene,frame,filter,weighting,points,samples,hardware,accum,seed,rmse,psnr,max_abs,"
                "seconds_median,seconds_min,seconds_max,reference",
                0),
            0u);
}

// --- the runner, through the command -----------------------------------------

std::string write_scene(const std::string& dir, const std::string& text) {
  const std::string path = dir + "/fence.json";
  std::ofstream(path) << text;
  return path;
}

// A fence at 1.3 slats per frame (period 8 px), two frames.
const char* kMovingFence = R"({"width": 48, "height": 4, "frames": [0, 1], "background": [0.1, 0.1, 0.1],
  "objects": [{"type": "fence", "period": 8, "duty": 0.5, "color": [0.9, 0.9, 0.9],
               "position": [0.3, 0], "motion": {"velocity": [10.4, 0]}}]})";

const char* kSweepBut =
    " --weightings weighted,importance --points grid,sobol"
    " --samples 1,4,16,64 --hardware accum,tbuffer:4 --seeds 2 --repeats 1 --no-plots";
const std::string kSweep = std::string(" --filters gaussian,box") + kSweepBut;
// Rows per frame: accum 2 filters x 2 weightings x (grid: 1 seed + sobol: 2
// seeds) x 4 N = 48; tbuffer:4 (importance, N = 4) 2 filters x 3 = 6.
constexpr int kRowsPerFrame = 48 + 6;

struct Csv {
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
};

Csv read_csv(const std::string& path) {
  Csv c;
  std::istringstream in(slurp(path));
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    // The filter specs hold commas inside quotes: split with the library's parser
    // for results.csv, by hand (quotes) otherwise.
    std::vector<std::string> f;
    std::string cur;
    bool q = false;
    for (char ch : line) {
      if (ch == '"') q = !q;
      else if (ch == ',' && !q) {
        f.push_back(cur);
        cur.clear();
      } else cur += ch;
    }
    f.push_back(cur);
    if (first) {
      c.header = f;
      first = false;
      continue;
    }
    std::map<std::string, std::string> m;
    for (std::size_t i = 0; i < f.size() && i < c.header.size(); ++i) m[c.header[i]] = f[i];
    c.rows.push_back(m);
  }
  return c;
}

double num(const std::map<std::string, std::string>& r, const std::string& k) {
  return std::stod(r.at(k));
}

TEST(StudyRunner, EveryRowPresentFiniteAndConvergingThenCachedAndResumed) {
  const std::string dir = temp_dir("study_runner");
  const std::string scene = write_scene(dir, kMovingFence);
  const std::string out = dir + "/out";
  const std::string cmd = "study '" + scene + "' --out '" + out + "'" + kSweep;

  const auto r = run_cli(cmd);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("exact (computed)"), std::string::npos) << r.out;
  const Csv results = read_csv(out + "/results.csv");
  ASSERT_EQ(results.rows.size(), std::size_t(2 * kRowsPerFrame));
  std::set<std::string> keys;
  for (const auto& row : results.rows) {
    for (const char* k : {"rmse", "psnr", "max_abs", "seconds_median", "bias", "spread", "contrast"})
      EXPECT_TRUE(std::isfinite(num(row, k))) << k;
    EXPECT_EQ(row.at("reference"), "exact");
    EXPECT_EQ(row.at("seed").empty(), row.at("points") == "grid");
    keys.insert(row.at("frame") + row.at("filter") + row.at("weighting") + row.at("points") +
                row.at("samples") + row.at("hardware") + row.at("seed"));
  }
  EXPECT_EQ(keys.size(), results.rows.size());

  // Grid and Sobol' errors fall with N for the Gaussian, in either weighting.
  const Csv summary = read_csv(out + "/summary.csv");
  std::map<std::string, double> err;
  for (const auto& row : summary.rows)
    if (row.at("hardware") == "accum")
      err[row.at("filter").substr(0, 4) + row.at("weighting") + row.at("points") + row.at("samples")] =
          num(row, "rmse_mean");
  for (const char* w : {"weighted", "importance"})
    for (const char* p : {"grid", "sobol"}) {
      const std::string k = std::string("gaus") + w + p;
      EXPECT_LT(err.at(k + "16"), err.at(k + "1")) << k;
      EXPECT_LT(err.at(k + "64"), err.at(k + "4")) << k;
      EXPECT_LT(err.at(k + "64"), 0.5 * err.at(k + "1")) << k;
    }

  // Again: the reference and every row are reused.
  const auto ref_dir = fs::path(out) / "reference";
  std::map<std::string, fs::file_time_type> stamps;
  for (const auto& e : fs::directory_iterator(ref_dir)) stamps[e.path().string()] = e.last_write_time();
  const auto again = run_cli(cmd);
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_EQ(again.out.find("(computed)"), std::string::npos) << again.out;
  EXPECT_NE(again.out.find(std::to_string(2 * kRowsPerFrame) + " from an earlier study, 0 run now"),
            std::string::npos)
      << again.out;
  for (const auto& e : fs::directory_iterator(ref_dir))
    EXPECT_EQ(stamps.at(e.path().string()), e.last_write_time()) << e.path();

  // A changed parameter makes new references (and new rows).
  const std::string changed_cmd =
      "study '" + scene + "' --out '" + out + "' --filters gaussian --spatial-samples 2" + kSweepBut;
  const auto changed = run_cli(changed_cmd);
  ASSERT_EQ(changed.status, 0) << changed.err;
  EXPECT_NE(changed.out.find("exact (computed)"), std::string::npos) << changed.out;
  EXPECT_NE(changed.out.find("0 from an earlier study"), std::string::npos) << changed.out;

  // An interrupted run: the last rows lost and the last line cut short. The
  // rerun redoes what is missing and leaves each run once.
  {
    std::istringstream in(slurp(out + "/results.csv"));
    std::vector<std::string> lines;
    std::string line;
    while (std::getline(in, line)) lines.push_back(line);
    std::ofstream cut(out + "/results.csv", std::ios::trunc);
    for (std::size_t i = 0; i + 20 < lines.size(); ++i) cut << lines[i] << "\n";
    cut << lines[lines.size() - 20].substr(0, 30);  // no newline: a half-written line
  }
  const auto resumed = run_cli(changed_cmd);
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  const Csv after = read_csv(out + "/results.csv");
  std::set<std::string> all;
  for (const auto& row : after.rows)
    all.insert(row.at("frame") + row.at("filter") + row.at("weighting") + row.at("points") +
               row.at("samples") + row.at("hardware") + row.at("seed") + row.at("spatial_samples"));
  EXPECT_EQ(all.size(), after.rows.size()) << "duplicate rows after resuming";
  // The first sweep's rows (spatial samples 1) and the gaussian sweep's (2: half the rows).
  EXPECT_EQ(after.rows.size(), std::size_t(2 * kRowsPerFrame + kRowsPerFrame));
  EXPECT_EQ(resumed.out.find(" 0 run now"), std::string::npos) << resumed.out;
  EXPECT_EQ(resumed.out.find(" 0 from an earlier study"), std::string::npos) << resumed.out;
}

TEST(StudyRunner, KilledMidSweepResumesWithoutDuplicates) {
  // SIGINT (then SIGKILL for good measure) about a second into a sweep that
  // takes several; the rerun completes it, each run once.
  const std::string dir = temp_dir("study_killed");
  const std::string scene = write_scene(dir, kMovingFence);
  const std::string out = dir + "/out";
  const std::string args = " --filters gaussian,box,triangle --points grid,jitter,sobol "
                           "--samples 1,4,16,64,256,1024 --hardware accum --seeds 3 --repeats 2 "
                           "--no-plots --quiet";
  const std::string cmd = std::string("timeout -s INT 1.5 '") + ACCUMCL_CLI_PATH + "' study '" +
                          scene + "' --out '" + out + "'" + args + " >/dev/null 2>&1";
  const int raw = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(raw));
  const int first = WEXITSTATUS(raw);
  EXPECT_TRUE(first == 124 || first == 0) << first;  // 124: timeout interrupted it
  const auto r = run_cli("study '" + scene + "' --out '" + out + "'" + args);
  ASSERT_EQ(r.status, 0) << r.err;
  const Csv after = read_csv(out + "/results.csv");
  // 3 filters x 2 weightings x 6 N x (grid 1 + jitter 3 + sobol 3) x 2 frames.
  EXPECT_EQ(after.rows.size(), std::size_t(3 * 2 * 6 * 7 * 2));
  std::set<std::string> all;
  for (const auto& row : after.rows)
    all.insert(row.at("frame") + row.at("filter") + row.at("weighting") + row.at("points") +
               row.at("samples") + row.at("seed"));
  EXPECT_EQ(all.size(), after.rows.size()) << "duplicate rows after resuming";
}

TEST(StudyRunner, SceneOutsideExactModeFallsBackToAHighNSobolReference) {
  // A fence turning while it races (about 10^5 events per sample) is beyond
  // exact mode's bound: the reference is the fp64 Sobol' render at 16 x the
  // largest N, and the CSV says so.
  const std::string dir = temp_dir("study_fallback");
  const std::string scene = write_scene(dir, R"({"width": 1, "height": 1, "frames": [0, 0],
    "objects": [{"type": "fence", "period": 16, "motion": {"velocity": [200000, 0],
                 "angular_velocity": 0.001}}]})");
  const std::string cmd = "study '" + scene + "' --out '" + dir + "/out' --filters gaussian "
                          "--weightings weighted --points grid --samples 1,4 --hardware accum "
                          "--repeats 1 --no-plots";
  const auto r = run_cli(cmd);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("exact integration refused"), std::string::npos) << r.out;
  const Csv results = read_csv(dir + "/out/results.csv");
  ASSERT_EQ(results.rows.size(), 2u);
  for (const auto& row : results.rows) EXPECT_EQ(row.at("reference"), "sobol:N=64,fp64");
  // The refusal is remembered with the cache: the second study neither
  // retries exact mode nor renders the reference again.
  const auto again = run_cli(cmd);
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_EQ(again.out.find("refused"), std::string::npos) << again.out;
  EXPECT_EQ(again.out.find("(computed)"), std::string::npos) << again.out;
}

TEST(StudyRunner, MultipassPathTimesTheSameImages) {
  // --path multipass times the pass-by-pass emulation; its images, and so its
  // errors, are the fused path's (the same arithmetic).
  const std::string dir = temp_dir("study_paths");
  const std::string scene = write_scene(dir, kMovingFence);
  const std::string base = "study '" + scene + "' --filters gaussian --weightings importance "
                           "--points grid,sobol --samples 4,16 --hardware accum --seeds 2 "
                           "--repeats 1 --no-plots --quiet --frames 1";
  ASSERT_EQ(run_cli(base + " --out '" + dir + "/fused'").status, 0);
  ASSERT_EQ(run_cli(base + " --out '" + dir + "/multi' --path multipass").status, 0);
  const Csv fused = read_csv(dir + "/fused/results.csv"), multi = read_csv(dir + "/multi/results.csv");
  ASSERT_EQ(fused.rows.size(), 6u);
  ASSERT_EQ(multi.rows.size(), fused.rows.size());
  std::map<std::string, double> rmse;
  for (const auto& row : fused.rows) rmse[row.at("points") + row.at("samples") + row.at("seed")] = num(row, "rmse");
  for (const auto& row : multi.rows) {
    EXPECT_EQ(row.at("path"), "multipass");
    EXPECT_NEAR(num(row, "rmse"), rmse.at(row.at("points") + row.at("samples") + row.at("seed")), 1e-6);
  }
}

TEST(StudyRunner, StillSceneHasNoBias) {
  const std::string dir = temp_dir("study_still");
  const std::string scene = write_scene(dir, R"({"width": 40, "height": 4, "frames": [0, 0],
    "objects": [{"type": "fence", "period": 8, "position": [0.3, 0]}]})");
  const auto r = run_cli("study '" + scene + "' --out '" + dir + "/out'" + kSweep + " --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  const Csv results = read_csv(dir + "/out/results.csv");
  ASSERT_EQ(results.rows.size(), std::size_t(kRowsPerFrame));
  for (const auto& row : results.rows) {
    EXPECT_LE(num(row, "bias"), 1e-6) << row.at("filter") << " " << row.at("points");
    EXPECT_LE(num(row, "rmse"), 1e-6);
  }
}

TEST(StudyRunner, PlotsAndReport) {
  const std::string dir = temp_dir("study_plots");
  const std::string scene = write_scene(dir, kMovingFence);
  const auto r = run_cli("study '" + scene + "' --out '" + dir + "/out' --frames 0 --filters gaussian "
                         "--points grid,jitter --samples 1,4,16 --hardware accum,tbuffer:4 --seeds 2 "
                         "--repeats 1 --accum fp32,fp16 --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"error_vs_samples.png", "error_vs_seconds.png", "accum_formats.png", "report.md"})
    EXPECT_GT(fs::file_size(dir + "/out/" + f), 100u) << f;
  const std::string report = slurp(dir + "/out/report.md");
  for (const char* s : {"Convergence slopes", "Pareto-optimal", "RMSE ≤ 0.01", "T-buffer", "tbuffer:4",
                        "Accumulation formats", "residual contrast"})
    EXPECT_NE(report.find(s), std::string::npos) << s;
}

TEST(StudyErrors, AFailingPlotScriptIsOneLineNotATraceback) {
  // A Python without matplotlib: the CSVs are written, the command exits 1
  // with one line that ends in the script's own last line.
  const std::string dir = temp_dir("study_python");
  const std::string scene = write_scene(dir, kMovingFence);
  const std::string python = dir + "/python";
  std::ofstream(python) << "#!/bin/sh\necho 'Traceback (most recent call last):' >&2\n"
                           "echo \"ModuleNotFoundError: No module named 'matplotlib'\" >&2\nexit 1\n";
  fs::permissions(python, fs::perms::owner_all);
  ::setenv("ACCUMCL_PYTHON", python.c_str(), 1);
  const auto r = run_cli("study '" + scene + "' --out '" + dir + "/out' --filters gaussian "
                         "--samples 1 --hardware accum --quiet");
  ::unsetenv("ACCUMCL_PYTHON");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("No module named 'matplotlib'"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("Traceback"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(dir + "/out/summary.csv"));
}

TEST(StudyErrors, BadInputExitsTwoWithOneLine) {
  const std::string dir = temp_dir("study_errors");
  const std::string scene = write_scene(dir, kMovingFence);
  const std::string base = "study '" + scene + "' --out '" + dir + "/out' --samples 1,4 --no-plots";
  struct Case {
    std::string args, says;
  };
  for (const Case& c : std::vector<Case>{
           {" --filters gaussian,sombrero", "--filters"},
           {" --filters sigma=1,gaussian", "--filters"},
           {" --samples 0", "--samples"},
           {" --samples 4,,8", "--samples"},
           {" --weightings weighted --hardware tbuffer:4", "no rows"},
           {" --hardware tbuffer:3", "--hardware"},
           {" --points grid,halton", "--points"},
           {" --accum fp8", "--accum"},
           {" --seeds 0", "--seeds"},
           {" --path sideways", "--path"},
       }) {
    const auto r = run_cli(base + c.args);
    EXPECT_EQ(r.status, 2) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.says), std::string::npos) << c.args << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.args << ": " << r.err;
  }
  // A folder that cannot be made: below a regular file, and under /proc.
  std::ofstream(dir + "/file") << "x";
  for (const std::string& bad : {dir + "/file/sub", std::string("/proc/accumcl-study")}) {
    const auto r = run_cli("study '" + scene + "' --out '" + bad + "' --samples 1 --no-plots");
    EXPECT_EQ(r.status, 2) << bad << ": " << r.err;
    EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
}

}  // namespace
}  // namespace accumcl
