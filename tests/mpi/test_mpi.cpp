// accumcl under mpirun (docs/cluster.md): the distributed commands against
// their single-process runs, and failures on one rank or on all of them.
// Built only when CMake found MPI; each test starts mpirun a few times.
#include "cli_runner.hpp"

#include "accumcl/image_io.hpp"

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

namespace {

namespace fs = std::filesystem;
using accumcl::testing::run_cli;
using accumcl::testing::temp_dir;

const std::string kScene = std::string(ACCUMCL_SOURCE_DIR) + "/examples/picket_fence.json";

// The launcher and its options, before the ranks' count or app contexts.
std::string mpirun_base() { return std::string("'") + ACCUMCL_MPIEXEC + "' --allow-run-as-root --oversubscribe"; }

std::string mpirun(int ranks) { return mpirun_base() + " -n " + std::to_string(ranks); }

int count(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

std::vector<std::string> names_in(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

// The pixels of two image files, bit for bit (EXR headers carry a date).
::testing::AssertionResult same_pixels(const std::string& a, const std::string& b) {
  const accumcl::Image x = accumcl::read_image(a), y = accumcl::read_image(b);
  if (x.width != y.width || x.height != y.height || x.channels != y.channels)
    return ::testing::AssertionFailure() << a << " and " << b << " differ in size";
  if (std::memcmp(x.pixels.data(), y.pixels.data(), x.pixels.size() * sizeof(float)) != 0)
    return ::testing::AssertionFailure() << a << " and " << b << " differ in their pixels";
  return ::testing::AssertionSuccess();
}

// The single-process render of frames 0-4 and the same under 2 and 3 ranks:
// the same files, the same bits, one summary line naming the ranks.
TEST(MpiRender, FramesOnTwoAndThreeRanksEqualTheSingleProcess) {
  const std::string args = " --frames 0-4 --samples 8 --filter triangle";
  const std::string one = temp_dir("mpi_frames_1");
  const auto r1 = run_cli("render '" + kScene + "' --out '" + one + "/f.####.exr'" + args);
  ASSERT_EQ(r1.status, 0) << r1.err;
  ASSERT_EQ(names_in(one).size(), 5u);
  for (int ranks : {2, 3}) {
    const std::string dir = temp_dir("mpi_frames_" + std::to_string(ranks));
    const auto r = run_cli("render '" + kScene + "' --out '" + dir + "/f.####.exr'" + args, mpirun(ranks));
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(count(r.out, "rendered 5 frames"), 1) << r.out;
    EXPECT_EQ(count(r.out, "on " + std::to_string(ranks) + " ranks"), 1) << r.out;
    EXPECT_EQ(names_in(dir), names_in(one));
    for (const std::string& f : names_in(one)) EXPECT_TRUE(same_pixels(one + "/" + f, dir + "/" + f));
  }
}

// --samples auto: frames on 2 ranks equal the single process, and the summary
// (passes per tile over every frame) and the cap's note are the job's, once.
TEST(MpiRender, SamplesAutoOnTwoRanksEqualsTheSingleProcess) {
  // --integrate passes: every tile by passes, so that the cap binds.
  const std::string args = " --frames 0-2 --samples auto:1/64 --max-samples 64 --spatial-samples 4 --integrate passes";
  const std::string one = temp_dir("mpi_auto_1"), two = temp_dir("mpi_auto_2");
  const auto r1 = run_cli("render '" + kScene + "' --out '" + one + "/f.####.exr'" + args);
  ASSERT_EQ(r1.status, 0) << r1.err;
  const auto r2 = run_cli("render '" + kScene + "' --out '" + two + "/f.####.exr'" + args, mpirun(2));
  ASSERT_EQ(r2.status, 0) << r2.err;
  ASSERT_EQ(names_in(one).size(), 3u);  // frames 0-2, else the comparison below compares nothing
  EXPECT_EQ(names_in(two), names_in(one));
  for (const std::string& f : names_in(one)) EXPECT_TRUE(same_pixels(one + "/" + f, two + "/" + f));
  // "--samples auto:TOL, of T tiles per frame ... still": the same words.
  auto passes = [](const std::string& out) {
    const auto at = out.find("--samples auto:");
    return at == std::string::npos ? std::string() : out.substr(at, out.find(" still", at) - at);
  };
  EXPECT_FALSE(passes(r1.out).empty()) << r1.out;
  EXPECT_EQ(passes(r2.out), passes(r1.out)) << r2.out;
  auto cap = [](const std::string& err) {
    const auto at = err.find("--max-samples 64 binds");
    return at == std::string::npos ? std::string() : err.substr(at, err.find('\n', at) - at);
  };
  EXPECT_FALSE(cap(r1.err).empty()) << r1.err;
  EXPECT_EQ(cap(r2.err), cap(r1.err)) << r2.err;
  EXPECT_EQ(count(r2.err, "binds"), 1) << r2.err;
  const auto split = run_cli("render '" + kScene + "' --out '" + two + "/x.exr' --frames 0 --samples auto --split passes",
                             mpirun(2));
  EXPECT_EQ(split.status, 2) << split.err;
  EXPECT_EQ(count(split.err, "accumcl:"), 1) << split.err;
  EXPECT_NE(split.err.find("accumcl: --split passes: --samples auto refines each tile in rounds on one device"),
            std::string::npos)
      << split.err;
}

// Issue 29: ranks started with other arguments (an MPMD launch, or a script
// that builds each rank's line) once ran on, each its own frames and
// passes, and mixed them under one name. Rank 0 now refuses at the start,
// one line naming the rank and the first argument that differs; exit 2,
// nothing written.
std::string mpmd(const std::string& first_args) {
  return mpirun_base() + " -np 1 '" + ACCUMCL_CLI_PATH + "' " + first_args + " : -np 1";
}

TEST(MpiAgreement, RanksWithOtherArgumentsAreRefusedByRankZero) {
  const std::string dir = temp_dir("mpi_agree_args");
  const std::string base = "render '" + kScene + "' --out '" + dir + "/f.####.exr'";
  struct Case {
    std::string rank0, rank1, says;
  };
  for (const Case& c : {Case{" --samples 2 --frames 0-7", " --samples 2 --frames 0-3",
                             "('--frames 0-3' against '--frames 0-7')"},
                        Case{" --frames 0-3 --samples 4", " --frames 0-3 --samples 8",
                             "('--samples 8' against '--samples 4')"},
                        Case{" --samples 2 --frames 0-3", " --samples 2 --frames 0-3 --full",
                             "('--full' against (no argument 9))"}}) {
    SCOPED_TRACE(c.rank0 + " | " + c.rank1);
    const auto r = run_cli(base + c.rank1, mpmd(base + c.rank0));
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(count(r.err, "accumcl:"), 1) << r.err;
    EXPECT_NE(r.err.find("accumcl: MPI ranks disagree: rank 1 of 2 was started with other arguments than rank 0 " +
                         c.says),
              std::string::npos)
        << r.err;
    EXPECT_TRUE(names_in(dir).empty());
  }
  // The same arguments on both: the job runs (4 frames, once each).
  const auto same = run_cli(base + " --samples 2 --frames 0-3", mpmd(base + " --samples 2 --frames 0-3"));
  EXPECT_EQ(same.status, 0) << same.err;
  EXPECT_EQ(names_in(dir).size(), 4u);
}

// The same arguments over other files: each rank in its own folder with a
// scene of its own under the same name. Refused naming the file.
TEST(MpiAgreement, RanksThatReadOtherScenesAreRefused) {
  const std::string dir = temp_dir("mpi_agree_scene");
  fs::create_directories(dir + "/a");
  fs::create_directories(dir + "/b");
  std::ofstream(dir + "/a/s.json") << R"({"width": 16, "height": 8, "frames": [0, 3], "objects": [{"type": "fence", "period": 4}]})";
  std::ofstream(dir + "/b/s.json") << R"({"width": 16, "height": 8, "frames": [0, 3], "objects": [{"type": "fence", "period": 6}]})";
  const std::string args = "render s.json --out 'f.####.exr' --samples 2";
  const std::string launcher = mpirun_base() + " -np 1 -wdir '" + dir + "/a' '" +
                               ACCUMCL_CLI_PATH + "' " + args + " : -np 1 -wdir '" + dir + "/b'";
  const auto r = run_cli(args, launcher);
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(count(r.err, "accumcl:"), 1) << r.err;
  EXPECT_NE(r.err.find("accumcl: MPI ranks disagree: rank 1 of 2 read other bytes than rank 0 from s.json"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(names_in(dir + "/a"), std::vector<std::string>{"s.json"});
  EXPECT_EQ(names_in(dir + "/b"), std::vector<std::string>{"s.json"});
  // The same bytes in both folders: the job runs.
  fs::copy_file(dir + "/a/s.json", dir + "/b/s.json", fs::copy_options::overwrite_existing);
  const auto same = run_cli(args, launcher);
  EXPECT_EQ(same.status, 0) << same.err;
  EXPECT_EQ(names_in(dir + "/a").size() + names_in(dir + "/b").size(), 2u + 4u);
}

TEST(MpiRender, BadSceneExitsTwoOnEveryRankWithTheMessageOnce) {
  const std::string dir = temp_dir("mpi_bad_scene");
  std::ofstream(dir + "/bad.json") << R"({"width": 8, "frames": [0, 3], "objects": []})";
  const auto single = run_cli("render '" + dir + "/bad.json' --out '" + dir + "/f.####.png'");
  ASSERT_EQ(single.status, 2);
  const std::string line = single.err.substr(0, single.err.find('\n'));
  ASSERT_NE(line.find("height"), std::string::npos) << line;
  const auto r = run_cli("render '" + dir + "/bad.json' --out '" + dir + "/f.####.png'", mpirun(3));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(count(r.err, line), 1) << r.err;
  EXPECT_EQ(count(r.err, "accumcl:"), 1) << r.err;
}

TEST(MpiRender, UnwritableOutputExitsTwoWithTheMessageOnce) {
  const std::string dir = temp_dir("mpi_unwritable");
  std::ofstream(dir + "/file") << "a file where the output directory would be";
  const std::string out = " --out '" + dir + "/file/f.####.png' --frames 0-3 --samples 2";
  const auto single = run_cli("render '" + kScene + "'" + out);
  ASSERT_EQ(single.status, 2) << single.err;
  ASSERT_NE(single.err.find("cannot create the directory"), std::string::npos) << single.err;
  const auto r = run_cli("render '" + kScene + "'" + out, mpirun(2));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(count(r.err, "cannot create the directory"), 1) << r.err;
  EXPECT_EQ(count(r.err, "accumcl:"), 1) << r.err;
}

// Frame 1 cannot be written (a directory holds its name): rank 1 fails in
// the first round, every rank stops there with its status, and the message
// appears once; no later frame is rendered.
TEST(MpiRender, OneFailingRankStopsEveryRank) {
  const std::string dir = temp_dir("mpi_one_fails");
  fs::create_directories(dir + "/f.0001.png");
  const auto single = run_cli("render '" + kScene + "' --out '" + dir + "/f.####.png' --frames 0-7 --samples 2");
  ASSERT_EQ(single.status, 1) << single.err;
  ASSERT_NE(single.err.find("is a directory"), std::string::npos) << single.err;
  fs::remove(dir + "/f.0000.png");
  const auto r = run_cli("render '" + kScene + "' --out '" + dir + "/f.####.png' --frames 0-7 --samples 2",
                         mpirun(2));
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_EQ(count(r.err, "is a directory"), 1) << r.err;
  EXPECT_EQ(count(r.err, "accumcl:"), 1) << r.err;
  EXPECT_TRUE(fs::exists(dir + "/f.0000.png"));
  for (int k = 2; k <= 7; ++k) EXPECT_FALSE(fs::exists(dir + "/f.000" + std::to_string(k) + ".png")) << k;
}

// --split passes, snorm16 with --overflow wrap: the blocks of 1, 2 and 3
// ranks add up modulo 2^16 to the single buffer's bits (a weighted
// Catmull-Rom schedule, whose running sum wraps on the white slats).
TEST(MpiSplitPasses, Snorm16WrapIsBitIdenticalForOneTwoAndThreeRanks) {
  const std::string dir = temp_dir("mpi_split_snorm16");
  // White slats moving slowly: inside them the running sum exceeds 1.
  const std::string scene = dir + "/white_fence.json";
  std::ofstream(scene) << R"({"width": 96, "height": 16, "frames": [0, 3], "objects": [
    {"type": "fence", "period": 12, "duty": 0.5, "color": [1, 1, 1], "motion": {"velocity": [0.25, 0]}}]})";
  const std::string args = " --frames 2 --samples 40 --filter catmull-rom --accum snorm16 "
                           "--color unorm8 --spatial-samples 4";
  const auto single = run_cli("render '" + scene + "' --out '" + dir + "/one.exr'" + args);
  ASSERT_EQ(single.status, 0) << single.err;
  const auto saturated = run_cli("render '" + scene + "' --out '" + dir + "/saturated.exr' --overflow saturate" + args);
  ASSERT_EQ(saturated.status, 0) << saturated.err;
  ASSERT_FALSE(same_pixels(dir + "/one.exr", dir + "/saturated.exr")) << "the running sum must wrap";
  const auto split1 = run_cli("render '" + scene + "' --out '" + dir + "/split1.exr' --split passes" + args);
  ASSERT_EQ(split1.status, 0) << split1.err;
  EXPECT_TRUE(same_pixels(dir + "/one.exr", dir + "/split1.exr"));
  for (int ranks : {2, 3}) {
    const std::string out = dir + "/split" + std::to_string(ranks) + ".exr";
    const auto r = run_cli("render '" + scene + "' --out '" + out + "' --split passes" + args, mpirun(ranks));
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(count(r.out, "rendered 1 frame (96x16, 40 passes"), 1) << r.out;
    EXPECT_TRUE(same_pixels(dir + "/one.exr", out)) << ranks << " ranks";
  }
}

// fp32 and fp64 on 3 ranks: within the bound of docs/cluster.md against the
// single process, and the same bits on a second run. Box, N = 60: sum|w| = 1,
// colours in [0, 1] (max c <= 1 + 2^-16 allowing for the spatial weights).
TEST(MpiSplitPasses, FloatFormatsWithinTheBoundAndRepeatable) {
  const int n = 60, ranks = 3;
  const std::string args = " --frames 1 --samples " + std::to_string(n) +
                           " --filter box --points jitter --spatial-samples 4";
  for (const char* format : {"fp32", "fp64"}) {
    const std::string dir = temp_dir(std::string("mpi_split_") + format);
    const std::string fmt = std::string(" --accum ") + format;
    const auto single = run_cli("render '" + kScene + "' --out '" + dir + "/one.exr'" + args + fmt);
    ASSERT_EQ(single.status, 0) << single.err;
    for (const char* run : {"a", "b"}) {
      const auto r = run_cli("render '" + kScene + "' --out '" + dir + "/" + run + ".exr' --split passes" +
                                 args + fmt, mpirun(ranks));
      ASSERT_EQ(r.status, 0) << r.err;
    }
    EXPECT_TRUE(same_pixels(dir + "/a.exr", dir + "/b.exr")) << format;
    const accumcl::Image one = accumcl::read_image(dir + "/one.exr"), got = accumcl::read_image(dir + "/a.exr");
    ASSERT_EQ(one.pixels.size(), got.pixels.size());
    const double u = std::string(format) == "fp32" ? std::ldexp(1.0, -24) : std::ldexp(1.0, -53);
    auto gamma = [u](double k) { return k * u / (1 - k * u); };
    const double blocks = std::ceil(double(n) / ranks) + ranks - 2;
    const double bound = (gamma(n - 1) + gamma(blocks)) * (1 + u) * (1 + std::ldexp(1.0, -16));
    double worst = 0;
    for (std::size_t i = 0; i < one.pixels.size(); ++i) {
      const double a = one.pixels[i], b = got.pixels[i];
      const double allowed = bound + (u < 1e-10 ? std::ldexp(1.0, -24) * (std::fabs(a) + std::fabs(b)) : 0.0);
      worst = std::max(worst, std::fabs(a - b) / allowed);
    }
    EXPECT_LE(worst, 1.0) << format;
  }
}

// The share rasterized under --split passes: a rank draws the still tiles
// once with its block, a rank without passes draws nothing. On a still
// scene every tile is still, so R ranks over N passes rasterize
// min(R, N) x W x H x S samples of the N x W x H x S of all passes: 2 passes
// on 3 ranks once reported 150% (the empty block counted its still tiles).
TEST(MpiSplitPasses, RasterizedShareCountsOnlyTheRanksWithPasses) {
  const std::string dir = temp_dir("mpi_split_share");
  const std::string scene = dir + "/still.json";
  std::ofstream(scene) << R"({"width": 8, "height": 4, "frames": [0, 0], "objects": [{"type": "fence", "period": 4}]})";
  struct Case {
    int ranks, passes;
  };
  for (const Case& c : {Case{1, 2}, Case{2, 2}, Case{3, 2}, Case{4, 2}, Case{3, 4}}) {
    SCOPED_TRACE(std::to_string(c.ranks) + " ranks, " + std::to_string(c.passes) + " passes");
    const auto r = run_cli("render '" + scene + "' --out '" + dir + "/x.exr' --split passes --samples " +
                               std::to_string(c.passes),
                           c.ranks > 1 ? mpirun(c.ranks) : std::string());
    ASSERT_EQ(r.status, 0) << r.err;
    const double share = 100.0 * std::min(c.ranks, c.passes) / c.passes;
    const double samples = std::min(c.ranks, c.passes) * 8.0 * 4.0 * 16.0;
    char want[96];
    std::snprintf(want, sizeof want, "rasterized %.3g samples per frame (%.3g%% of all)", samples, share);
    EXPECT_NE(r.out.find(want), std::string::npos) << want << "\n" << r.out;
  }
}

TEST(MpiSplitPasses, SaturateIsRefusedWithOneLine) {
  const std::string dir = temp_dir("mpi_split_saturate");
  const auto r = run_cli("render '" + kScene + "' --out '" + dir + "/x.exr' --frames 0 --split passes "
                         "--accum snorm16 --overflow saturate",
                         mpirun(2));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(count(r.err, "--split passes: --overflow saturate"), 1) << r.err;
  EXPECT_EQ(count(r.err, "accumcl:"), 1) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/x.exr"));
}

// --- study ---------------------------------------------------------------

// results.csv or summary.csv as lines of fields (quotes kept), the header first.
std::vector<std::vector<std::string>> csv_fields(const std::string& path) {
  std::vector<std::vector<std::string>> rows;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    std::vector<std::string> f;
    std::string cell;
    bool quoted = false;  // RFC 4180: a quoted field may hold commas
    for (char c : line) {
      if (c == '"') {
        quoted = !quoted;
        cell += c;
      } else if (c == ',' && !quoted) {
        f.push_back(cell);
        cell.clear();
      } else {
        cell += c;
      }
    }
    f.push_back(cell);
    rows.push_back(f);
  }
  return rows;
}

// Two CSV files field for field, leaving out the columns named `timed` (the
// seconds, which depend on what else runs).
::testing::AssertionResult same_csv_except(const std::string& a, const std::string& b,
                                           const std::vector<std::string>& timed) {
  const auto x = csv_fields(a), y = csv_fields(b);
  if (x.empty() || y.empty()) return ::testing::AssertionFailure() << a << " or " << b << " is empty";
  if (x.size() != y.size())
    return ::testing::AssertionFailure() << a << " has " << x.size() << " lines, " << b << " " << y.size();
  if (x[0] != y[0]) return ::testing::AssertionFailure() << "the headers differ";
  std::vector<bool> skip(x[0].size(), false);
  for (std::size_t c = 0; c < x[0].size(); ++c)
    skip[c] = std::find(timed.begin(), timed.end(), x[0][c]) != timed.end();
  for (std::size_t i = 1; i < x.size(); ++i) {
    if (x[i].size() != y[i].size()) return ::testing::AssertionFailure() << "line " << i << " differs in width";
    for (std::size_t c = 0; c < x[i].size(); ++c)
      if (!skip[c] && x[i][c] != y[i][c])
        return ::testing::AssertionFailure() << "line " << i << ", column " << x[0][c] << ": "
                                             << x[i][c] << " against " << y[i][c];
  }
  return ::testing::AssertionSuccess();
}

const std::string kStudyScene = R"({"width": 48, "height": 8, "frames": [0, 1], "objects": [
  {"type": "fence", "period": 12, "duty": 0.5, "motion": {"velocity": [5, 0]}}]})";
const std::string kStudyArgs = " --filters gaussian,box:width=0.5 --weightings weighted,importance "
                               "--points grid,sobol --samples 2,8 --hardware accum,tbuffer:2 "
                               "--seeds 2 --repeats 1 --no-plots";

// The sweep on 2 and 3 ranks writes the single process's results.csv and
// summary.csv, row for row and digit for digit, but for the seconds.
TEST(MpiStudy, TwoAndThreeRanksWriteTheSingleProcessResults) {
  const std::string dir = temp_dir("mpi_study");
  const std::string scene = dir + "/fence.json";
  std::ofstream(scene) << kStudyScene;
  const auto one = run_cli("study '" + scene + "' --out '" + dir + "/one'" + kStudyArgs);
  ASSERT_EQ(one.status, 0) << one.err;
  const std::vector<std::string> timed = {"seconds_median", "seconds_min", "seconds_max", "seconds",
                                          "check"};  // each row's check covers its seconds
  for (int ranks : {2, 3}) {
    const std::string out = dir + "/ranks" + std::to_string(ranks);
    const auto r = run_cli("study '" + scene + "' --out '" + out + "'" + kStudyArgs, mpirun(ranks));
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(count(r.out, "study of fence:"), 1) << r.out;
    EXPECT_EQ(count(r.out, "on " + std::to_string(ranks) + " ranks"), 1) << r.out;
    EXPECT_TRUE(same_csv_except(dir + "/one/results.csv", out + "/results.csv", timed)) << ranks;
    EXPECT_TRUE(same_csv_except(dir + "/one/summary.csv", out + "/summary.csv", timed)) << ranks;
  }
}

// Resume under MPI: a results.csv cut in the middle of a line is completed
// by a 3-rank rerun, every run once; a rerun after that computes nothing.
TEST(MpiStudy, ResumesACutResultsFileWithoutDuplicates) {
  const std::string dir = temp_dir("mpi_study_resume");
  const std::string scene = dir + "/fence.json";
  std::ofstream(scene) << kStudyScene;
  const std::string out = dir + "/out";
  const auto full = run_cli("study '" + scene + "' --out '" + out + "'" + kStudyArgs, mpirun(2));
  ASSERT_EQ(full.status, 0) << full.err;
  const auto before = csv_fields(out + "/results.csv");
  ASSERT_GT(before.size(), 10u);
  {
    std::ifstream in(out + "/results.csv");
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::ofstream(out + "/results.csv", std::ios::trunc) << text.substr(0, text.size() / 2);
  }
  const auto r = run_cli("study '" + scene + "' --out '" + out + "'" + kStudyArgs, mpirun(3));
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<std::string> timed = {"seconds_median", "seconds_min", "seconds_max", "check"};
  // Rows come back in another order (kept ones first): compare as sets.
  auto keyed = [&](const std::vector<std::vector<std::string>>& rows) {
    std::vector<std::string> keys;
    for (std::size_t i = 1; i < rows.size(); ++i) {
      std::string k;
      for (std::size_t c = 0; c < rows[i].size(); ++c)
        if (std::find(timed.begin(), timed.end(), rows[0][c]) == timed.end()) k += rows[i][c] + ",";
      keys.push_back(k);
    }
    std::sort(keys.begin(), keys.end());
    return keys;
  };
  const auto after = csv_fields(out + "/results.csv");
  EXPECT_EQ(keyed(after), keyed(before));
  const auto again = run_cli("study '" + scene + "' --out '" + out + "'" + kStudyArgs, mpirun(2));
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_EQ(count(again.out, " 0 run now"), 1) << again.out;
}

TEST(MpiStudy, UnwritableOutputExitsTwoWithTheMessageOnce) {
  const std::string dir = temp_dir("mpi_study_unwritable");
  const std::string scene = dir + "/fence.json";
  std::ofstream(scene) << kStudyScene;
  std::ofstream(dir + "/file") << "a file where the output directory would be";
  const std::string cmd = "study '" + scene + "' --out '" + dir + "/file/out'" + kStudyArgs;
  const auto single = run_cli(cmd);
  ASSERT_EQ(single.status, 2) << single.err;
  const std::string line = single.err.substr(0, single.err.find('\n'));
  const auto r = run_cli(cmd, mpirun(3));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(count(r.err, line), 1) << r.err;
  EXPECT_EQ(count(r.err, "accumcl:"), 1) << r.err;
}

// resample: 40 input frames at 8 fps into 2 fps with a triangle of radius one
// output frame, so output k's taps are input frames 4k-3 .. 4k+3.
constexpr int kResampleInputs = 40;
const std::string kResampleArgs = " --in-rate 8 --out-rate 2 --filter triangle --quiet";

std::string write_resample_inputs(const std::string& dir, int odd_one_out = -1) {
  for (int j = 0; j < kResampleInputs; ++j) {
    const int w = j == odd_one_out ? 11 : 12;
    accumcl::Image img(w, 6, 3);
    for (std::size_t i = 0; i < img.pixels.size(); ++i)
      img.pixels[i] = 0.01f * static_cast<float>((i * 7 + static_cast<std::size_t>(j) * 13) % 97);
    accumcl::write_image(accumcl::frame_path(dir + "/in.####.exr", j), img);
  }
  return dir + "/in.####.exr";
}

// The N of "resampled N input frames": the frames decoded, summed over ranks.
long long decoded(const std::string& out) {
  const auto at = out.find("resampled ");
  return at == std::string::npos ? -1 : std::stoll(out.substr(at + 10));
}

// Outputs spread over 2 and 3 ranks are the single process's files, bit for
// bit; each rank decodes only its block's inputs: adjacent blocks share at
// most the 2·4 − 1 input frames two neighbouring outputs' supports have in
// common, so the job decodes at most that many more per boundary.
TEST(MpiResample, TwoAndThreeRanksWriteTheSingleProcessFrames) {
  const std::string dir = temp_dir("mpi_resample");
  const std::string in = write_resample_inputs(dir);
  const std::string one = dir + "/one";
  fs::create_directories(one);
  const std::string summary = " --in-rate 8 --out-rate 2 --filter triangle";
  const auto r1 = run_cli("resample --in '" + in + "' --out '" + one + "/o.####.exr'" + summary);
  ASSERT_EQ(r1.status, 0) << r1.err;
  const long long decoded1 = decoded(r1.out);
  ASSERT_GE(decoded1, kResampleInputs - 2) << r1.out;
  ASSERT_GE(names_in(one).size(), 9u);
  for (int ranks : {2, 3}) {
    const std::string out = dir + "/ranks" + std::to_string(ranks);
    fs::create_directories(out);
    const auto r = run_cli("resample --in '" + in + "' --out '" + out + "/o.####.exr'" + summary, mpirun(ranks));
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(count(r.out, "resampled "), 1) << r.out;
    EXPECT_EQ(count(r.out, "on " + std::to_string(ranks) + " ranks"), 1) << r.out;
    EXPECT_EQ(names_in(out), names_in(one));
    for (const std::string& f : names_in(one)) EXPECT_TRUE(same_pixels(one + "/" + f, out + "/" + f)) << f;
    EXPECT_GE(decoded(r.out), decoded1) << r.out;
    EXPECT_LE(decoded(r.out), decoded1 + (ranks - 1) * 7) << r.out;
  }
}

// A frame of another size in the last rank's block: every rank exits 2
// before any output is written, the single process's message once.
TEST(MpiResample, BadFrameInOneBlockExitsTwoBeforeAnyOutput) {
  const std::string dir = temp_dir("mpi_resample_bad");
  const std::string in = write_resample_inputs(dir, 37);
  fs::create_directories(dir + "/one");
  fs::create_directories(dir + "/three");
  const auto single = run_cli("resample --in '" + in + "' --out '" + dir + "/one/o.####.exr'" + kResampleArgs);
  ASSERT_EQ(single.status, 2) << single.err;
  const std::string line = single.err.substr(0, single.err.find('\n'));
  ASSERT_NE(line.find("in.0037.exr"), std::string::npos) << line;
  const auto r = run_cli("resample --in '" + in + "' --out '" + dir + "/three/o.####.exr'" + kResampleArgs, mpirun(3));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(count(r.err, line), 1) << r.err;
  EXPECT_EQ(count(r.err, "accumcl:"), 1) << r.err;
  EXPECT_TRUE(names_in(dir + "/three").empty());
}

// --skip-existing under 3 ranks: the outputs removed (one in the first and one
// in the last block) are made again, equal to the first run's; the note counts
// the job's outputs once.
TEST(MpiResample, SkipExistingRemakesOnlyTheMissingOutputs) {
  const std::string dir = temp_dir("mpi_resample_resume");
  const std::string in = write_resample_inputs(dir);
  const std::string out = dir + "/out", ref = dir + "/ref";
  fs::create_directories(out);
  fs::create_directories(ref);
  ASSERT_EQ(run_cli("resample --in '" + in + "' --out '" + ref + "/o.####.exr'" + kResampleArgs).status, 0);
  const auto full = run_cli("resample --in '" + in + "' --out '" + out + "/o.####.exr'" + kResampleArgs, mpirun(3));
  ASSERT_EQ(full.status, 0) << full.err;
  const std::vector<std::string> names = names_in(out);
  ASSERT_GE(names.size(), 9u);
  fs::remove(out + "/" + names[1]);
  fs::remove(out + "/" + names[names.size() - 2]);
  const auto r = run_cli("resample --in '" + in + "' --out '" + out + "/o.####.exr' --skip-existing --in-rate 8 "
                         "--out-rate 2 --filter triangle",
                         mpirun(3));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(count(r.err, std::to_string(names.size() - 2) + " output frame(s) already present, 2 to make"), 1)
      << r.err;
  EXPECT_EQ(names_in(out), names);
  for (const std::string& f : names) EXPECT_TRUE(same_pixels(ref + "/" + f, out + "/" + f)) << f;
}

// A failure on one rank part-way through its block (an output whose name a
// directory holds, in the last block) ends every rank with the single
// process's status and the message once.
TEST(MpiResample, OneFailingRankStopsEveryRank) {
  const std::string dir = temp_dir("mpi_resample_fails");
  const std::string in = write_resample_inputs(dir);
  fs::create_directories(dir + "/one/o.0008.exr");
  fs::create_directories(dir + "/three/o.0008.exr");
  const auto single = run_cli("resample --in '" + in + "' --out '" + dir + "/one/o.####.exr'" + kResampleArgs);
  ASSERT_EQ(single.status, 1) << single.err;
  ASSERT_NE(single.err.find("is a directory"), std::string::npos) << single.err;
  const auto r = run_cli("resample --in '" + in + "' --out '" + dir + "/three/o.####.exr'" + kResampleArgs, mpirun(3));
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_EQ(count(r.err, "is a directory"), 1) << r.err;
  EXPECT_EQ(count(r.err, "accumcl:"), 1) << r.err;
}

// More ranks than outputs: the ranks without a block still take part, and
// the two outputs are the single process's.
TEST(MpiResample, MoreRanksThanOutputs) {
  const std::string dir = temp_dir("mpi_resample_few");
  const std::string in = write_resample_inputs(dir);
  fs::create_directories(dir + "/one");
  fs::create_directories(dir + "/three");
  const std::string args = kResampleArgs + " --out-frames 4-5";
  ASSERT_EQ(run_cli("resample --in '" + in + "' --out '" + dir + "/one/o.####.exr'" + args).status, 0);
  const auto r = run_cli("resample --in '" + in + "' --out '" + dir + "/three/o.####.exr'" + args, mpirun(3));
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_EQ(names_in(dir + "/three"), names_in(dir + "/one"));
  EXPECT_EQ(names_in(dir + "/one").size(), 2u);
  for (const std::string& f : names_in(dir + "/one"))
    EXPECT_TRUE(same_pixels(dir + "/one/" + f, dir + "/three/" + f)) << f;
}

// Ctrl-C on mpirun: it passes SIGTERM to every rank and kills the ranks
// still running soon after the first exits. No rank may leave a partial file
// (a rank that waited for its write under way was killed before removing
// it), every output present reads back whole, and the line appears once.
void interrupt_mpirun(const std::vector<std::string>& args, const std::string& out_dir, int width, int height) {
  std::vector<std::string> all{ACCUMCL_MPIEXEC, "--allow-run-as-root", "--oversubscribe", "-n", "2", ACCUMCL_CLI_PATH};
  all.insert(all.end(), args.begin(), args.end());
  const std::string err = out_dir + ".err";
  const pid_t pid = accumcl::testing::spawn_with_default_signals(all, err);
  ASSERT_GT(pid, 0);
  // The moment: a temporary file there (a write under way) after 2 outputs.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  int status = 0;
  for (;;) {
    int finished = 0;
    bool temp = false;
    std::error_code ec;
    for (fs::directory_iterator it(out_dir, ec), end; !ec && it != end; it.increment(ec))
      if (it->path().filename().string().find(".tmp") != std::string::npos)
        temp = true;
      else
        ++finished;
    if (temp && finished >= 2) break;
    ASSERT_NE(::waitpid(pid, &status, WNOHANG), pid) << "the job ended before the signal: " << accumcl::testing::slurp(err);
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "the moment never came";
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  const std::string message = accumcl::testing::slurp(err);
  // Interrupted itself, Open MPI's mpirun (4.1) ends the ranks with SIGTERM
  // and exits 1 (its own status for an aborted job; 6 runs of 6). A rank
  // that died instead (a crash) would add mpirun's "exited on signal" banner.
  EXPECT_TRUE(WIFEXITED(status)) << message;
  EXPECT_EQ(WEXITSTATUS(status), 1) << message;
  EXPECT_EQ(message.find("exited on signal"), std::string::npos) << message;
  EXPECT_EQ(count(message, "interrupted by SIG"), 1) << message;
  EXPECT_EQ(count(message, "accumcl:"), 1) << message;
  int present = 0;
  for (const fs::directory_entry& e : fs::directory_iterator(out_dir)) {
    const std::string name = e.path().filename().string();
    EXPECT_EQ(name.find(".tmp"), std::string::npos) << "left behind: " << name;
    const accumcl::Image img = accumcl::read_image(e.path().string());
    EXPECT_EQ(img.width, width) << name;
    EXPECT_EQ(img.height, height) << name;
    ++present;
  }
  EXPECT_GE(present, 2);
}

TEST(MpiInterrupt, RenderLeavesNoPartialFileAndTheLineOnce) {
  const std::string dir = temp_dir("mpi_interrupt_render");
  std::ofstream(dir + "/fence.json") << R"({"width": 512, "height": 512, "frames": [0, 399],
    "objects": [{"type": "fence", "period": 24, "motion": {"velocity": [7, 0]}}]})";
  const std::string out = dir + "/out";
  fs::create_directories(out);
  interrupt_mpirun({"render", dir + "/fence.json", "--out", out + "/f.####.exr", "--samples", "2",
                    "--spatial-samples", "1"},
                   out, 512, 512);
}

TEST(MpiInterrupt, ResampleLeavesNoPartialFileAndTheLineOnce) {
  const std::string dir = temp_dir("mpi_interrupt_resample");
  for (int j = 0; j < 80; ++j) {
    accumcl::Image img(512, 512, 3);
    for (std::size_t i = 0; i < img.pixels.size(); ++i)
      img.pixels[i] = static_cast<float>(((i * 2654435761u) ^ static_cast<std::size_t>(j) * 40503u) % 251) / 250.0f;
    accumcl::write_image(accumcl::frame_path(dir + "/in.####.exr", j), img);
  }
  const std::string out = dir + "/out";
  fs::create_directories(out);
  interrupt_mpirun({"resample", "--in", dir + "/in.####.exr", "--in-rate", "4", "--out-rate", "2", "--filter",
                    "box", "--out", out + "/o.####.png", "--png-compression", "9"},
                   out, 512, 512);
}

}  // namespace
