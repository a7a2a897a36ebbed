// `accumcl study`: the metric functions against images with known answers,
// the sweep's lists and settings, the CSV, and the runner end to end (rows,
// convergence, a still scene, the reference cache, resume, bad input).
#include "accumcl/study.hpp"

#include "accumcl/error.hpp"

#include "cli_runner.hpp"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <stdlib.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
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
  // Every line cut short is rejected, wherever the cut falls (inside the
  // last field too: a shorter reference key parsed as a row of its own, and
  // the resume added the run again), and so is a line altered in any field.
  for (std::size_t n = 0; n < line.size(); ++n)
    EXPECT_FALSE(study::parse_csv_line(line.substr(0, n))) << "cut to " << n << ": " << line.substr(0, n);
  std::string altered = line;
  altered[altered.find("0.0123")] = '1';
  EXPECT_FALSE(study::parse_csv_line(altered)) << altered;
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

// The complete rows of a results.csv (the library's parser: a line cut short
// is not one), as it is at this moment.
std::vector<study::Row> complete_rows(const std::string& path) {
  std::vector<study::Row> rows;
  std::istringstream in(slurp(path));
  std::string line;
  std::getline(in, line);  // the header
  while (std::getline(in, line))
    if (auto r = study::parse_csv_line(line)) rows.push_back(*r);
  return rows;
}

// The columns of a row that do not depend on the clock, keyed by its run.
std::map<std::string, std::string> deterministic(const std::vector<study::Row>& rows) {
  std::map<std::string, std::string> m;
  for (study::Row r : rows) {
    r.seconds_median = r.seconds_min = r.seconds_max = 0;
    m[study::run_key(r)] = study::csv_line(r);
  }
  return m;
}

// Waits for `pid` (a child of this process); its exit status, 128+N when
// signal N ended it, -1 after `seconds` (it is then killed).
int wait_for(pid_t pid, double seconds) {
  for (int i = 0; i < int(seconds * 100); ++i) {
    int status = 0;
    if (::waitpid(pid, &status, WNOHANG) == pid)
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    ::usleep(10000);
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  return -1;
}

TEST(StudyRunner, InterruptedMidSweepExits130AndResumesToTheUninterruptedRows) {
  // SIGINT once results.csv holds a complete row and the study is still
  // running (the N = 1024 settings keep it busy for a second or more after
  // the first rows): exit 130 and one line; the partial file has some rows, not all;
  // the rerun completes it with every run once, equal (but for the clock) to
  // an uninterrupted study's rows.
  const std::string dir = temp_dir("study_killed");
  const std::string scene = dir + "/wide.json";
  std::ofstream(scene) << R"({"width": 512, "height": 8, "frames": [0, 1], "background": [0.1, 0.1, 0.1],
    "objects": [{"type": "fence", "period": 8, "duty": 0.5, "color": [0.9, 0.9, 0.9],
                 "position": [0.3, 0], "motion": {"velocity": [10.4, 0]}}]})";
  const std::vector<std::string> args = {"--filters", "gaussian", "--points", "grid,sobol",
                                         "--samples", "1,16,256,1024", "--hardware", "accum",
                                         "--seeds", "2", "--repeats", "1", "--no-plots", "--quiet"};
  // 2 weightings x 4 N x (grid 1 + sobol 2) x 2 frames.
  const std::size_t expected = 2 * 4 * 3 * 2;
  auto argv = [&](const std::string& out) {
    std::vector<std::string> v{ACCUMCL_CLI_PATH, "study", scene, "--out", out};
    v.insert(v.end(), args.begin(), args.end());
    return v;
  };
  std::string quoted_args;
  for (const std::string& a : args) quoted_args += " " + a;

  const std::string out = dir + "/out";
  const pid_t pid = testing::spawn_with_default_signals(argv(out), dir + "/first.err");
  ASSERT_GT(pid, 0);
  std::size_t seen = 0;
  for (int i = 0; i < 6000 && seen == 0; ++i) {  // up to 60 s
    int status = 0;
    ASSERT_NE(::waitpid(pid, &status, WNOHANG), pid) << "the study ended before it wrote a row: "
                                                     << slurp(dir + "/first.err");
    if (fs::exists(out + "/results.csv")) seen = complete_rows(out + "/results.csv").size();
    if (seen == 0) ::usleep(10000);
  }
  ASSERT_GT(seen, 0u) << "no row within 60 s";
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  EXPECT_EQ(wait_for(pid, 30), 130);
  const std::string err = slurp(dir + "/first.err");
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(err.find("interrupted by SIGINT"), std::string::npos) << err;
  const std::vector<study::Row> partial = complete_rows(out + "/results.csv");
  EXPECT_GE(partial.size(), seen);
  ASSERT_LT(partial.size(), expected) << "the study was not interrupted mid-sweep";

  const auto resumed = run_cli("study '" + scene + "' --out '" + out + "'" + quoted_args);
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  const auto whole = run_cli("study '" + scene + "' --out '" + dir + "/whole'" + quoted_args);
  ASSERT_EQ(whole.status, 0) << whole.err;
  const std::vector<study::Row> after = complete_rows(out + "/results.csv");
  EXPECT_EQ(after.size(), expected);
  const auto got = deterministic(after), want = deterministic(complete_rows(dir + "/whole/results.csv"));
  EXPECT_EQ(got.size(), after.size()) << "duplicate rows after resuming";
  EXPECT_EQ(want.size(), expected);
  EXPECT_EQ(got, want);
  // The rows kept from before the interrupt are the uninterrupted study's.
  for (const auto& [key, line] : deterministic(partial)) EXPECT_EQ(want.count(key) ? want.at(key) : "", line);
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

// --- the reference cache, the folder's lock, the rows' checks --------------

const char* kSmallSweep =
    " --weightings weighted --points grid --samples 1,4 --hardware accum --repeats 1 --no-plots";

int count_of(const std::string& text, const std::string& what) {
  int n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(StudyCache, AnEditedShutterCurveOrSpriteMakesNewReferencesAndRows) {
  const std::string dir = temp_dir("study_files");
  {
    // A curve:file= filter: the reference and rows follow the file's contents.
    const std::string scene = write_scene(dir, kMovingFence), curve = dir + "/shutter.csv";
    std::ofstream(curve) << "t,weight\n-0.5,1\n0.5,1\n";
    const std::string cmd = "study '" + scene + "' --out '" + dir + "/curve' --filters curve:file=" + curve + kSmallSweep;
    const auto first = run_cli(cmd);
    ASSERT_EQ(first.status, 0) << first.err;
    EXPECT_EQ(count_of(first.out, "curve:file=" + curve + ", frame 0: exact (computed)"), 1) << first.out;
    const auto same = run_cli(cmd);
    EXPECT_NE(same.out.find("4 from an earlier study, 0 run now"), std::string::npos) << same.out;
    std::ofstream(curve, std::ios::trunc) << "t,weight\n-0.5,0\n0,1\n0.5,0\n";
    const auto edited = run_cli(cmd);
    ASSERT_EQ(edited.status, 0) << edited.err;
    EXPECT_EQ(count_of(edited.out, "curve:file=" + curve + ", frame 0: exact (computed)"), 1) << edited.out;
    EXPECT_NE(edited.out.find("0 from an earlier study, 4 run now"), std::string::npos) << edited.out;
  }
  {
    // An image object: the same for its PNG.
    const std::string scene = dir + "/sprite.json", png = dir + "/sprite.png";
    std::ofstream(scene) << R"({"width": 16, "height": 4, "frames": [0, 0], "objects": [
      {"type": "image", "path": "sprite.png", "position": [8, 2], "motion": {"velocity": [3, 0]}}]})";
    write_image(png, Image(4, 4, 3, 0.8f));
    const std::string cmd = "study '" + scene + "' --out '" + dir + "/sprite' --filters box" + kSmallSweep;
    const auto first = run_cli(cmd);
    ASSERT_EQ(first.status, 0) << first.err;
    EXPECT_NE(first.out.find("frame 0: exact (computed)"), std::string::npos) << first.out;
    write_image(png, Image(4, 4, 3, 0.3f));
    const auto edited = run_cli(cmd);
    ASSERT_EQ(edited.status, 0) << edited.err;
    EXPECT_NE(edited.out.find("box:width=1, frame 0: exact (computed)"), std::string::npos) << edited.out;
    EXPECT_NE(edited.out.find("0 from an earlier study, 2 run now"), std::string::npos) << edited.out;
  }
}

TEST(StudyCache, AnEditedMeshFileOrMaterialMakesNewReferencesAndRows) {
  // A 3D scene's files (World::files) are hashed into the key as sprites are.
  const std::string dir = temp_dir("study_mesh_files");
  const std::string scene = dir + "/mesh.json";
  std::ofstream(scene) << R"({"width": 16, "height": 4, "frames": [0, 0], "camera": {}, "lights": [{}],
    "objects": [{"type": "mesh", "path": "t.obj", "motion": {"velocity": [0.1, 0, 0]}}]})";
  std::ofstream(dir + "/t.mtl") << "newmtl a\nKd 1 0 0\n";
  std::ofstream(dir + "/t.obj") << "mtllib t.mtl\nv 0 0 -2\nv 1 0 -2\nv 0 1 -2\nusemtl a\nf 1 2 3\n";
  const std::string cmd = "study '" + scene + "' --out '" + dir + "/out' --filters box" + kSmallSweep;
  const auto first = run_cli(cmd);
  ASSERT_EQ(first.status, 0) << first.err;
  // The reference is the pass render's (exact integration does not take meshes): computed, whatever its method.
  EXPECT_NE(first.out.find("frame 0: sobol:N=64,fp64 (computed)"), std::string::npos) << first.out;
  const auto same = run_cli(cmd);
  EXPECT_NE(same.out.find("2 from an earlier study, 0 run now"), std::string::npos) << same.out;
  for (const auto& [file, text] : {std::pair<std::string, std::string>{"t.obj", "mtllib t.mtl\nv 0 0 -2\nv 2 0 -2\nv 0 1 -2\nusemtl a\nf 1 2 3\n"},
                                   {"t.mtl", "newmtl a\nKd 0 1 0\n"}}) {
    std::ofstream(dir + "/" + file, std::ios::trunc) << text;
    const auto edited = run_cli(cmd);
    ASSERT_EQ(edited.status, 0) << edited.err;
    EXPECT_NE(edited.out.find("frame 0: sobol:N=64,fp64 (computed)"), std::string::npos) << file << ": " << edited.out;
    EXPECT_NE(edited.out.find("0 from an earlier study, 2 run now"), std::string::npos) << file << ": " << edited.out;
  }
}

TEST(StudyCache, ARefusalOfTheEnvironmentIsNotRemembered) {
  // ACCUMCL_MAX_ALLOC_BYTES=200 leaves exact mode (and then the runs) no room:
  // that refusal is the environment's, and the next study, without the
  // limit, integrates exactly instead of reusing the fallback.
  const std::string dir = temp_dir("study_env_refusal");
  const std::string scene = write_scene(dir, kMovingFence);
  const std::string cmd = "study '" + scene + "' --out '" + dir + "/out' --filters gaussian" + kSmallSweep;
  const auto limited = run_cli(cmd, "ACCUMCL_MAX_ALLOC_BYTES=200");
  EXPECT_NE(limited.out.find("exact integration refused"), std::string::npos) << limited.out;
  const auto r = run_cli(cmd);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.out.find("refused"), std::string::npos) << r.out;
  const Csv results = read_csv(dir + "/out/results.csv");
  ASSERT_EQ(results.rows.size(), 4u);
  for (const auto& row : results.rows) EXPECT_EQ(row.at("reference"), "exact") << row.at("frame");
}

TEST(StudyCache, ACachedReferenceOfTheWrongSizeOrValuesIsComputedAgain) {
  const std::string dir = temp_dir("study_checksums");
  const std::string scene = write_scene(dir, kMovingFence), out = dir + "/out";
  const std::string cmd = "study '" + scene + "' --out '" + out + "' --filters gaussian" + kSmallSweep;
  ASSERT_EQ(run_cli(cmd).status, 0);
  const auto before = deterministic(complete_rows(out + "/results.csv"));
  ASSERT_EQ(before.size(), 4u);
  // Four references (gaussian and comb, frames 0 and 1): two replaced by a
  // 2 x 2 image, two by an image of the right size and the wrong values.
  std::vector<std::string> images;
  for (const auto& e : fs::directory_iterator(out + "/reference"))
    if (e.path().extension() == ".exr") images.push_back(e.path().string());
  std::sort(images.begin(), images.end());
  ASSERT_EQ(images.size(), 4u);
  for (std::size_t i = 0; i < images.size(); ++i)
    write_image(images[i], i % 2 ? Image(48, 4, 1, 0.25f) : Image(2, 2, 1, 0.5f));
  fs::remove(out + "/results.csv");
  const auto again = run_cli(cmd);
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_EQ(count_of(again.out, "does not match its checksum"), 4) << again.out;
  EXPECT_EQ(count_of(again.out, "exact (computed)"), 4) << again.out;
  EXPECT_EQ(deterministic(complete_rows(out + "/results.csv")), before);
  EXPECT_EQ(again.err.find("no rows"), std::string::npos) << again.err;
}

TEST(StudyCache, AResultsFileCutInsideItsLastFieldResumesWithoutDuplicates) {
  const std::string dir = temp_dir("study_cut_last_field");
  const std::string scene = write_scene(dir, kMovingFence), out = dir + "/out";
  const std::string cmd = "study '" + scene + "' --out '" + out + "' --filters gaussian" + kSmallSweep;
  ASSERT_EQ(run_cli(cmd).status, 0);
  const auto before = deterministic(complete_rows(out + "/results.csv"));
  for (std::size_t cut : {1, 3, 9}) {
    std::string text = slurp(out + "/results.csv");
    ASSERT_EQ(text.back(), '\n');
    std::ofstream(out + "/results.csv", std::ios::trunc) << text.substr(0, text.size() - 1 - cut);
    const auto r = run_cli(cmd);
    ASSERT_EQ(r.status, 0) << r.err;
    // The last setting (both frames' rows) is run again.
    EXPECT_NE(r.out.find("2 from an earlier study, 2 run now"), std::string::npos) << cut << ": " << r.out;
    const Csv after = read_csv(out + "/results.csv");
    EXPECT_EQ(after.rows.size(), 4u) << "cut " << cut << " characters from the end";
    EXPECT_EQ(deterministic(complete_rows(out + "/results.csv")), before);
  }
}

TEST(StudyCache, OneStudyAtATimeInAFolder) {
  const std::string dir = temp_dir("study_lock");
  const std::string scene = write_scene(dir, kMovingFence), out = dir + "/out";
  const std::string cmd = "study '" + scene + "' --out '" + out + "' --filters gaussian" + kSmallSweep;
  fs::create_directories(out);
  const std::string lock = out + "/study.lock";
  {
    // Held (by this process, as a study holds it): refused with one line.
    const int fd = ::open(lock.c_str(), O_RDWR | O_CREAT, 0644);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::flock(fd, LOCK_EX), 0);
    const std::string pid = std::to_string(::getpid()) + "\n";
    ASSERT_EQ(::write(fd, pid.data(), pid.size()), ssize_t(pid.size()));
    const auto r = run_cli(cmd);
    ::close(fd);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("another study (pid " + std::to_string(::getpid()) + ")"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out + "/results.csv"));
  }
  {
    // Left by a study that died (its pid ended, nothing holds the lock): taken.
    const pid_t child = ::fork();
    if (child == 0) ::_exit(0);
    ASSERT_EQ(::waitpid(child, nullptr, 0), child);
    std::ofstream(lock, std::ios::trunc) << child << "\n";
    const auto r = run_cli(cmd);
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(read_csv(out + "/results.csv").rows.size(), 4u);
  }
  {
    // Two studies started together into one folder: one waits for nothing,
    // the other is refused or runs after it; either way every run is in
    // results.csv once.
    const std::string both = dir + "/both";
    std::vector<std::string> argv{ACCUMCL_CLI_PATH, "study", scene, "--out", both, "--quiet"};
    for (const char* a : {"--filters", "gaussian,box", "--weightings", "weighted,importance", "--points",
                          "grid,sobol", "--samples", "1,4,16,64", "--hardware", "accum,tbuffer:4",
                          "--seeds", "2", "--repeats", "1", "--no-plots"})
      argv.push_back(a);
    const pid_t a = testing::spawn_with_default_signals(argv, dir + "/a.err");
    const pid_t b = testing::spawn_with_default_signals(argv, dir + "/b.err");
    ASSERT_GT(a, 0);
    ASSERT_GT(b, 0);
    const int sa = wait_for(a, 120), sb = wait_for(b, 120);
    for (const auto& [status, err] : {std::pair{sa, slurp(dir + "/a.err")}, std::pair{sb, slurp(dir + "/b.err")}})
      if (status != 0) {
        EXPECT_EQ(status, 2) << err;
        EXPECT_NE(err.find("another study"), std::string::npos) << err;
      }
    EXPECT_TRUE(sa == 0 || sb == 0) << sa << " " << sb;
    const std::vector<study::Row> rows = complete_rows(both + "/results.csv");
    EXPECT_EQ(rows.size(), std::size_t(2 * kRowsPerFrame));
    EXPECT_EQ(deterministic(rows).size(), rows.size()) << "duplicate rows";
  }
}

TEST(StudyRunner, TiledFramesGiveTheSameRows) {
  // ACCUMCL_MAX_ALLOC_BYTES=400: the 48 x 4 frame's buffers do not fit in
  // one piece (exact mode's doubles need 48 x 8 = 384 bytes a row), so the
  // references and every run are drawn in bands: `render` of this scene
  // under the same limit says how (4 bands of a row for exact mode, 2 of 2
  // rows for passes). Tiling changes no bit: the rows are the untiled study's.
  const std::string dir = temp_dir("study_tiled");
  const std::string scene = write_scene(dir, kMovingFence);
  const std::string sweep = " --filters gaussian,box --points grid,sobol --samples 1,4,16 --hardware accum,tbuffer:4 "
                            "--seeds 2 --repeats 1 --no-plots";
  for (const char* how : {"--integrate exact", "--samples 4 --fused", "--samples 4 --hardware tbuffer:4 --weighting importance"}) {
    const auto r = run_cli("render '" + scene + "' --out '" + dir + "/t.exr' --frames 0 --spatial-samples 1 " + how,
                           "ACCUMCL_MAX_ALLOC_BYTES=400");
    ASSERT_EQ(r.status, 0) << how << ": " << r.err;
    EXPECT_NE(r.err.find("do not fit in one piece: rendering each frame in"), std::string::npos) << how << ": " << r.err;
  }
  const auto tiled = run_cli("study '" + scene + "' --out '" + dir + "/tiled'" + sweep, "ACCUMCL_MAX_ALLOC_BYTES=400");
  ASSERT_EQ(tiled.status, 0) << tiled.err;
  const auto whole = run_cli("study '" + scene + "' --out '" + dir + "/whole'" + sweep);
  ASSERT_EQ(whole.status, 0) << whole.err;
  const auto a = deterministic(complete_rows(dir + "/tiled/results.csv")),
             b = deterministic(complete_rows(dir + "/whole/results.csv"));
  // 2 filters x 2 weightings x 3 N x 3 runs + tbuffer:4 (importance, N = 4) x 2 filters x 3, per frame.
  EXPECT_EQ(b.size(), std::size_t(2 * (2 * 2 * 3 * 3 + 2 * 3)));
  EXPECT_EQ(a, b);
  for (const auto& row : read_csv(dir + "/tiled/results.csv").rows) EXPECT_EQ(row.at("reference"), "exact");
}

// The fence of kMovingFence seen at pixel centre p at time t: 0.9 on a slat
// (left edges at 0.3 + 10.4 t mod 8, 4 px wide), 0.1 between.
double fence_at(double p, double t) {
  const double u = std::fmod(p - 0.3 - 10.4 * t, 8.0);
  return (u < 0 ? u + 8 : u) < 4 ? 0.9 : 0.1;
}

// The fundamental's contrast (docs/study.md) of a fence row against the still one.
double contrast_of(const std::function<double(double)>& row, const std::function<double(double)>& still) {
  double re = 0, im = 0, sre = 0, sim = 0;
  for (int x = 0; x < 48; ++x) {
    const double a = 2 * M_PI * (x + 0.5) / 8;
    re += row(x + 0.5) * std::cos(a), im -= row(x + 0.5) * std::sin(a);
    sre += still(x + 0.5) * std::cos(a), sim -= still(x + 0.5) * std::sin(a);
  }
  return (re * sre + im * sim) / (sre * sre + sim * sim);
}

TEST(StudyRunner, ContrastIsTheFundamentalsOfTheRunsAndOfTheExactIntegral) {
  // The contrast columns against the fence computed here from its
  // definition: `contrast_reference` from the exact time integral of the
  // filter over the slat pattern (the Gaussian's mass between crossings by
  // erf), `contrast` of a grid run from the schedule's definition (weighted:
  // t_i = -R + 2R (i + 1/2)/N, w_i = h(t_i) / sum h; importance: t_i the
  // filter's quantile at (i + 1/2)/N, w_i = 1/N), both at pixel centres
  // (one spatial sample) against the still fence at the frame.
  const std::string dir = temp_dir("study_contrast");
  const std::string scene = write_scene(dir, kMovingFence);
  const auto r = run_cli("study '" + scene + "' --out '" + dir + "/out' --filters gaussian,box "
                         "--weightings weighted,importance --points grid --samples 1,4,16,64 --hardware accum "
                         "--repeats 1 --no-plots --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  const double sigma = 0.5;
  struct F {
    double radius;
    std::function<double(double)> h;          // h(t) up to a factor
    std::function<double(double, double)> mass;  // its mass on [a, b], the same factor aside
  };
  const F gauss{3 * sigma, [&](double t) { return std::exp(-t * t / (2 * sigma * sigma)); },
                [&](double a, double b) { return std::erf(b / (sigma * std::sqrt(2.0))) - std::erf(a / (sigma * std::sqrt(2.0))); }};
  const F box{0.5, [](double) { return 1.0; }, [](double a, double b) { return b - a; }};
  auto exact = [](const F& f, double p, double k) {
    // Crossings of slat edges within the support, then the mass of each
    // piece on which the pixel sees a slat.
    std::vector<double> ts{-f.radius, f.radius};
    for (int j = -100; j <= 100; ++j) {
      const double t = (p - 0.3 - 4.0 * j) / 10.4 - k;
      if (std::fabs(t) < f.radius) ts.push_back(t);
    }
    std::sort(ts.begin(), ts.end());
    double covered = 0, all = f.mass(-f.radius, f.radius);
    for (std::size_t i = 0; i + 1 < ts.size(); ++i)
      if (fence_at(p, k + 0.5 * (ts[i] + ts[i + 1])) > 0.5) covered += f.mass(ts[i], ts[i + 1]);
    return 0.1 + 0.8 * covered / all;
  };
  auto grid = [](const F& f, int n, double p, double k) {
    double sum = 0, w = 0;
    for (int i = 0; i < n; ++i) {
      const double t = -f.radius + 2 * f.radius * (i + 0.5) / n;
      sum += f.h(t) * fence_at(p, k + t);
      w += f.h(t);
    }
    return sum / w;
  };
  auto importance = [](const F& f, int n, double p, double k) {
    // t_i = F^-1((i + 1/2) / N), F the filter's CDF (bisection), w_i = 1/N.
    double sum = 0;
    for (int i = 0; i < n; ++i) {
      const double u = (i + 0.5) / n * f.mass(-f.radius, f.radius);
      double lo = -f.radius, hi = f.radius;
      for (int it = 0; it < 100; ++it) (f.mass(-f.radius, 0.5 * (lo + hi)) < u ? lo : hi) = 0.5 * (lo + hi);
      sum += fence_at(p, k + 0.5 * (lo + hi));
    }
    return sum / n;
  };
  const Csv results = read_csv(dir + "/out/results.csv");
  ASSERT_EQ(results.rows.size(), 2u * 2u * 2u * 4u);
  for (const auto& row : results.rows) {
    const F& f = row.at("filter").rfind("gaussian", 0) == 0 ? gauss : box;
    const double k = num(row, "frame");
    const int n = int(num(row, "samples"));
    auto still = [&](double p) { return fence_at(p, k); };
    const double want_ref = contrast_of([&](double p) { return exact(f, p, k); }, still);
    const bool weighted = row.at("weighting") == "weighted";
    const double want = contrast_of(
        [&](double p) { return weighted ? grid(f, n, p, k) : importance(f, n, p, k); }, still);
    EXPECT_NEAR(num(row, "contrast_reference"), want_ref, 1e-5) << row.at("filter") << " frame " << k;
    EXPECT_NEAR(num(row, "contrast"), want, 1e-5)
        << row.at("filter") << " " << row.at("weighting") << " N=" << n << " frame " << k;
  }
}

TEST(StudyRunner, AnInterruptWhilePlottingEndsTheScriptAndLeavesNoPlot) {
  // A Python whose savefig waits 4 s first (and says when it starts): the
  // study is interrupted inside it. The command exits 130 with one line, the
  // script ends with it, and no plot, report or temporary file is left.
  const std::string dir = temp_dir("study_plot_interrupt");
  const std::string scene = write_scene(dir, kMovingFence), out = dir + "/out";
  const std::string mark = dir + "/savefig", pidfile = dir + "/python.pid";
  std::ofstream(dir + "/slow.py") << "import runpy, sys, time\nimport matplotlib\nmatplotlib.use('Agg')\n"
                                     "import matplotlib.figure as F\norig = F.Figure.savefig\n"
                                     "def slow(self, *a, **k):\n    open('" << mark << "', 'w').close()\n"
                                     "    time.sleep(4)\n    return orig(self, *a, **k)\n"
                                     "F.Figure.savefig = slow\nsys.argv = sys.argv[1:]\n"
                                     "runpy.run_path(sys.argv[0], run_name='__main__')\n";
  const std::string python = dir + "/python";
  std::ofstream(python) << "#!/bin/sh\necho $$ > '" << pidfile << "'\nexec /usr/bin/python3 '" << dir
                        << "/slow.py' \"$@\"\n";
  fs::permissions(python, fs::perms::owner_all);
  ::setenv("ACCUMCL_PYTHON", python.c_str(), 1);
  const pid_t pid = testing::spawn_with_default_signals(
      {ACCUMCL_CLI_PATH, "study", scene, "--out", out, "--frames", "0", "--filters", "gaussian", "--points",
       "grid", "--samples", "1,4", "--hardware", "accum", "--repeats", "1", "--quiet"},
      dir + "/study.err");
  ::unsetenv("ACCUMCL_PYTHON");
  ASSERT_GT(pid, 0);
  for (int i = 0; i < 6000 && !fs::exists(mark); ++i) {
    int status = 0;
    ASSERT_NE(::waitpid(pid, &status, WNOHANG), pid) << slurp(dir + "/study.err");
    ::usleep(10000);
  }
  ASSERT_TRUE(fs::exists(mark)) << "the script never reached savefig";
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  EXPECT_EQ(wait_for(pid, 30), 130);
  const std::string err = slurp(dir + "/study.err");
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  // The script (the shell's pid: it exec'd Python) is gone within a second,
  // long before its savefig would have written.
  const std::string proc = "/proc/" + slurp(pidfile).substr(0, slurp(pidfile).find('\n'));
  auto running = [&] {
    const std::string stat = slurp(proc + "/stat");
    const std::size_t paren = stat.rfind(')');
    return paren != std::string::npos && paren + 2 < stat.size() && stat[paren + 2] != 'Z';
  };
  for (int i = 0; i < 100 && running(); ++i) ::usleep(10000);
  const bool outlived = running();
  EXPECT_FALSE(outlived) << "the plot script outlived the command";
  // One left running finishes its savefig: the folder then shows what it wrote.
  for (int i = 0; outlived && i < 1000 && running(); ++i) ::usleep(10000);
  for (const auto& e : fs::directory_iterator(out)) {
    const std::string name = e.path().filename().string();
    EXPECT_TRUE(name == "results.csv" || name == "summary.csv" || name == "skipped.txt" ||
                name == "reference" || name == "study.lock")
        << name;
  }
}

TEST(StudyErrors, MessagesThatNameTheCause) {
  const std::string dir = temp_dir("study_messages");
  const std::string scene = write_scene(dir, kMovingFence);
  {
    // --samples auto:1/0: the tolerance must be positive (not "no tolerance").
    const auto r = run_cli("render '" + scene + "' --out '" + dir + "/f.####.exr' --samples auto:1/0");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("must be positive"), std::string::npos) << r.err;
    EXPECT_EQ(r.err.find("has no tolerance"), std::string::npos) << r.err;
  }
  {
    // DIR/reference a file.
    fs::create_directories(dir + "/ref_file");
    std::ofstream(dir + "/ref_file/reference") << "x";
    const auto r = run_cli("study '" + scene + "' --out '" + dir + "/ref_file' --filters gaussian" + kSmallSweep);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(dir + "/ref_file/reference is not a directory"), std::string::npos) << r.err;
  }
  {
    // results.csv cannot grow (a file size limit stands in for a full disk:
    // the write fails with EFBIG rather than ENOSPC): the reason is given.
    const std::string cmd = "study '" + scene + "' --out '" + dir + "/full' --filters gaussian";
    ASSERT_EQ(run_cli(cmd + kSmallSweep + " --quiet").status, 0);  // the references, and 4 rows
    const auto r = run_cli(cmd + " --weightings weighted --points grid,sobol --samples 1,4,16,64 "
                                 "--hardware accum --repeats 1 --no-plots --quiet",
                           "trap '' XFSZ; ulimit -f 4;");
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find("cannot append to " + dir + "/full/results.csv: File too large"), std::string::npos)
        << r.err;
  }
}

}  // namespace
}  // namespace accumcl
