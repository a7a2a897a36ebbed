// Exact integration's bound on the work per sample and what it refuses
// (docs/render.md, "Exact integration"; docs/reliability.md), the reach skip
// as the event counts show it, and exact mode's output options.
#include "cli_runner.hpp"
#include "scene_builder.hpp"

#include "accumcl/error.hpp"
#include "accumcl/exact.hpp"
#include "accumcl/frames.hpp"
#include "accumcl/image_io.hpp"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>

namespace accumcl {
namespace {

using testing::run_cli;
using testing::temp_dir;

std::string write_scene(const std::string& dir, const std::string& name, const std::string& json) {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << json;
  return path;
}

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

// A 16 x 16 fence of period 1 at 2.1e6 px/frame crosses every sample
// 2 x 2.1e6 = 4.2e6 times under render's default box of one frame, past the
// 4e6 search steps of the bound. Every sample runs out, and the
// refusal once came after every sample had spent its budget: 97 s at four
// spatial samples. It now comes after one sample's budget.
TEST(ExactBound, AFenceFarTooFastIsRefusedWithinSecondsNotAfterItsFrame) {
  const std::string dir = temp_dir("exact_bound_fence");
  const std::string scene = write_scene(
      dir, "fence.json",
      R"({"width": 16, "height": 16, "objects": [{"type": "fence", "period": 1, "duty": 0.5,
          "motion": {"velocity": [2.1e6, 0]}}]})");
  const auto start = std::chrono::steady_clock::now();
  const auto r = run_cli("render " + scene + " --integrate exact --spatial-samples 4 --out " + dir +
                         "/f.exr");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("objects[0] (fence) crosses a sample too often"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("over 4000000 search steps"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("slower motion"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/f.exr"));
  // Generous for a loaded machine (one sample's budget is about 0.1 s; the
  // old refusal took 97 s).
  EXPECT_LT(seconds, 10.0);
}

// CPU seconds of the children reaped so far (the command's own time, not
// the wall clock of a loaded machine).
double children_cpu() {
  rusage u{};
  getrusage(RUSAGE_CHILDREN, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

// A refusal that the five samples before the frame miss (a small star
// spinning 2e5 turns per frame, away from the frame's centre and corners):
// the device skips every pixel not yet begun once one sample has run out,
// and a pixel stops at its first. It once took 28 s of CPU at 4 spatial
// samples (108 s at 16), each sample inside the star spending its budget.
TEST(ExactBound, ARefusalTheSamplesBeforeTheFrameMissComesSoon) {
  const std::string dir = temp_dir("exact_bound_spin");
  const std::string scene = write_scene(
      dir, "spin.json",
      R"({"width": 32, "height": 32, "objects": [{"type": "star", "center": [8, 5], "radius": 3,
          "spokes": 36, "motion": {"angular_velocity": 200000}}]})");
  const double before = children_cpu();
  const auto r = run_cli("render " + scene + " --integrate exact --spatial-samples 4 --out " + dir +
                         "/f.exr");
  const double cpu = children_cpu() - before;
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("objects[0] (star) crosses a sample too often"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/f.exr"));
  EXPECT_LT(cpu, 10.0);  // 0.4 s measured
}

// A still polygon never crosses a sample, yet a scene of more than 32 edges
// searches each edge at every event: 4 000 100 edges spend the 4e6 steps at
// the first event. The refusal says so, and gives no advice about motion
// (it once said "crosses a sample too often ... slower motion").
TEST(ExactBound, AStillPolygonOfTooManyEdgesIsRefusedForItsEdgesNotForMotion) {
  constexpr int n = 4'000'100;
  std::vector<Vec2> ring(n);
  for (int i = 0; i < n; ++i)
    ring[static_cast<std::size_t>(i)] = {3.0 * std::cos(2 * M_PI * i / n),
                                         3.0 * std::sin(2 * M_PI * i / n)};
  const Scene s = testing::scene(2, 2, {testing::polygon({1, 1}, std::move(ring))});
  const auto h = parse_filter("box");
  try {
    reference_exact(s, *h, {{0, 0, 1}}, {0, 0.0}, 1);
    ADD_FAILURE() << "no refusal";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("objects[0] (polygon)"), std::string::npos) << m;
    EXPECT_NE(m.find("4000100 edges"), std::string::npos) << m;
    EXPECT_NE(m.find("fewer edges (polygon vertices)"), std::string::npos) << m;
    EXPECT_EQ(m.find("motion"), std::string::npos) << m;
    EXPECT_EQ(m.find("crosses a sample"), std::string::npos) << m;
  }
}

// The same bound where something moves: a fence crossing each sample 1.2e5
// times is far inside the bound alone (one step per event), but beside a
// 40-gon the scene has 41 edges, each searched at every event: 4.9e6 steps.
// The advice then names both.
TEST(ExactBound, ManyEdgesAndFastMotionNameBoth) {
  const std::string dir = temp_dir("exact_bound_edges");
  std::string points;
  for (int i = 0; i < 40; ++i)
    points += std::string(i ? "," : "") + "[" + std::to_string(2 * std::cos(2 * M_PI * i / 40)) +
              "," + std::to_string(2 * std::sin(2 * M_PI * i / 40)) + "]";
  const std::string scene = write_scene(
      dir, "s.json",
      R"({"width": 4, "height": 4, "objects": [{"type": "fence", "period": 1, "duty": 0.5,
          "motion": {"velocity": [60000, 0]}}, {"type": "polygon", "center": [2, 2], "points": [)" +
          points + R"(]}]})");
  const auto r = run_cli("render " + scene + " --integrate exact --spatial-samples 1 --out " + dir +
                         "/f.exr");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("the scene's 41 edges (more than 32"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("slower motion"), std::string::npos) << r.err;
}

// The summary's "N events per sample on average, M at most".
struct Events {
  double mean = -1;
  long most = -1;
};
Events events_of(const std::string& err) {
  std::smatch m;
  Events e;
  if (std::regex_search(err, m, std::regex(R"(([0-9.]+) events per sample on average, ([0-9]+) at most)"))) {
    e.mean = std::stod(m[1]);
    e.most = std::stol(m[2]);
  }
  return e;
}

// An object that stays beyond its reach of a sample over the whole window
// is not followed: its crossings, which change nothing, are no events. A
// still scene has one segment per sample (the definition of an event: the
// end of a segment); a fast star 100 px below the frame, radius 3, whose
// rays sweep past every sample's direction many times, leaves that at one.
// The same star through the frame adds events (the count can tell).
TEST(ExactBound, AnObjectOutOfReachAddsNoEvents) {
  const std::string dir = temp_dir("exact_bound_reach");
  const std::string still = R"({"type": "polygon", "points": [[1, 1], [6, 1], [3, 7]]})";
  auto star = [](double y) {
    return R"({"type": "star", "center": [4, )" + std::to_string(y) +
           R"(], "radius": 3, "spokes": 8, "motion": {"velocity": [50, 0]}})";
  };
  auto render = [&](const std::string& objects) {
    const std::string scene = write_scene(
        dir, "s.json", R"({"width": 8, "height": 8, "objects": [)" + objects + "]}");
    const auto r = run_cli("render " + scene + " --integrate exact --spatial-samples 4 --out " +
                           dir + "/f.exr");
    EXPECT_EQ(r.status, 0) << r.err;
    return events_of(r.out);
  };
  const Events alone = render(still), far = render(still + "," + star(108)),
               near = render(still + "," + star(4));
  EXPECT_EQ(alone.mean, 1.0);
  EXPECT_EQ(alone.most, 1);
  EXPECT_EQ(far.mean, 1.0);
  EXPECT_EQ(far.most, 1);
  EXPECT_GT(near.most, 2);
}

double srgb(double c) { return c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055; }

// --channels and --transfer in exact mode: a still scene's exact value is
// its colour (here the background, one segment per sample); 4 channels
// carry alpha 1, and --transfer srgb encodes an 8-bit file with the sRGB
// curve, rounded to nearest.
TEST(ExactOutputs, ChannelsAndTransferApply) {
  const std::string dir = temp_dir("exact_outputs");
  const std::string scene = write_scene(
      dir, "s.json", R"({"width": 3, "height": 2, "background": [0.2, 0.4, 0.6], "objects": []})");
  const std::string base = "render " + scene + " --integrate exact --quiet --spatial-samples 1 ";
  auto r = run_cli(base + "--channels 4 --out " + dir + "/a.exr");
  ASSERT_EQ(r.status, 0) << r.err;
  const Image a = read_image(dir + "/a.exr");
  ASSERT_EQ(a.channels, 4);
  const float want[4] = {0.2f, 0.4f, 0.6f, 1.0f};
  for (std::size_t i = 0; i < a.pixels.size(); ++i) EXPECT_EQ(a.pixels[i], want[i % 4]) << i;

  r = run_cli(base + "--channels 1 --out " + dir + "/g.exr");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(read_image(dir + "/g.exr").channels, 1);

  for (const char* transfer : {"linear", "srgb"}) {
    r = run_cli(base + "--transfer " + transfer + " --out " + dir + "/t.png");
    ASSERT_EQ(r.status, 0) << r.err;
    const Image t = read_image(dir + "/t.png");  // k / 255
    ASSERT_EQ(t.channels, 3);
    for (std::size_t i = 0; i < t.pixels.size(); ++i) {
      const double c = want[i % 3];
      const double encoded = std::string(transfer) == "srgb" ? srgb(c) : c;
      EXPECT_EQ(std::lround(t.pixels[i] * 255.0), std::lround(encoded * 255.0))
          << transfer << " value " << i;
    }
  }
}

// Frame numbers are at most 2^36 (kMaxFrameNumber) on every command that
// takes them: one line, exit 2, past it; the bound itself is taken.
// `schedule --frame 9007199254740993` (2^53 + 1) was once read as a double,
// 2^53, and printed that frame's schedule.
TEST(FrameBound, EveryCommandRefusesFramesPastTheBound) {
  const std::string dir = temp_dir("frame_bound");
  const std::string past = std::to_string(kMaxFrameNumber + 1);
  const std::string fence = R"({"type": "fence", "period": 4, "motion": {"velocity": [1, 0]}})";
  const std::string scene = write_scene(
      dir, "s.json", R"({"width": 4, "height": 2, "objects": [)" + fence + "]}");
  const std::string far = write_scene(
      dir, "far.json",
      R"({"width": 4, "height": 2, "frames": [0, )" + past + R"(], "objects": [)" + fence + "]}");
  const std::string out = " --out " + dir + "/o/f.####.exr";
  struct Case {
    std::string args, starts;
  };
  const std::vector<Case> cases = {
      {"schedule --filter box --samples 2 --frame " + past, "accumcl: --frame: "},
      {"schedule --filter box --samples 2 --frame -" + past, "accumcl: --frame: "},
      {"schedule --filter box --samples 2 --frame 9007199254740993", "accumcl: --frame: "},
      {"render " + scene + " --quiet --frames " + past + out, "accumcl: --frames: "},
      {"render " + scene + " --quiet --integrate exact --frames -" + past + out, "accumcl: --frames: "},
      {"render " + far + " --quiet" + out, "accumcl: " + far + ": frames[1]: "},
      {"study " + scene + " --out " + dir + "/study --frames " + past, "accumcl: --frames: "},
      {"resample --in " + dir + "/in.####.exr --in-rate 2 --out-rate 1 --filter box --in-frames 0-" +
           past + out,
       "accumcl: --in-frames: "},
  };
  for (const Case& c : cases) {
    const auto r = run_cli(c.args);
    EXPECT_EQ(r.status, 2) << c.args << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1) << c.args << ": " << r.err;
    EXPECT_EQ(r.err.rfind(c.starts, 0), 0u) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(std::to_string(kMaxFrameNumber)), std::string::npos) << c.args << ": " << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(dir + "/o"));
  // At the bound: the schedule of a frame-independent point set is frame 0's.
  const std::string grid = "schedule --samples 4 --filter gaussian --weighting importance --points grid";
  const auto top = run_cli(grid + " --frame " + std::to_string(kMaxFrameNumber));
  const auto zero = run_cli(grid + " --frame 0");
  EXPECT_EQ(top.status, 0) << top.err;
  EXPECT_EQ(top.out, zero.out);
}

// One moving object of each kind placed so that its state at frame k is its
// state at frame 0 in another scene (positions p0 - v k exact as doubles,
// turns of 1/64 per frame, a fence of period 16 at 4 px/frame): exact
// integration of frame k then equals that of frame 0, with the shutter
// offset 0.3 (a time k + 0.3 that a double at 2^36 holds only to 2^-17).
// It once counted time from frame 0: at k = 2^28 a translating star was
// 0.34 off, at 2^36 every type was off (a spinning star by 1.4e-5).
Scene at_frame(std::int64_t k, int type) {
  const double s = -4.0 * static_cast<double>(k);  // exact for |k| <= 2^51
  Motion spin;
  spin.angular_velocity = 1.0 / 64;
  switch (type) {
    case 0: return testing::scene(32, 4, {testing::fence(16, 0.5, {}, testing::velocity(4, 0))});
    case 1: return testing::scene(32, 16, {testing::star({16 + s, 8}, 12, 12, testing::velocity(4, 0))});
    case 2: return testing::scene(32, 16, {testing::star({16, 8}, 12, 12, spin)});
    case 3: return testing::scene(32, 16, {testing::wheel({16, 8}, 7, 4, 2, 2, 2, spin)});
    default:
      return testing::scene(
          32, 16, {testing::polygon({s, 0}, {{4, 2}, {25, 4}, {12, 14}}, testing::velocity(4, 0))});
  }
}

TEST(FrameBound, ExactIntegrationOfFrameKIsThatOfFrameZero) {
  const auto h = parse_filter("box");
  const std::vector<SpatialSample> pattern = {{0.13, -0.21, 0.5}, {-0.3, 0.27, 0.5}};
  for (int type = 0; type < 5; ++type)
    for (std::int64_t k : {std::int64_t{1} << 28, kMaxFrameNumber, std::int64_t{1} << 50}) {
      SCOPED_TRACE("type " + std::to_string(type) + ", frame " + std::to_string(k));
      const std::vector<double> want = reference_exact(at_frame(0, type), *h, pattern, {0, 0.3}, 1);
      const std::vector<double> got = reference_exact(at_frame(k, type), *h, pattern, {k, 0.3}, 1);
      ASSERT_EQ(got.size(), want.size());
      double worst = 0;
      for (std::size_t i = 0; i < got.size(); ++i) worst = std::max(worst, std::fabs(got[i] - want[i]));
      EXPECT_LE(worst, 1e-9);
    }
}

// The pass path at the bound: the same scenes, frame 2^36 against frame 0,
// bit for bit (measured: equal up to 2^37, a spinning star differs from 2^38).
TEST(FrameBound, PassRendersAtTheBoundAreThoseOfFrameZero) {
  const std::string dir = temp_dir("frame_bound_passes");
  const std::string k = std::to_string(kMaxFrameNumber), x = std::to_string(16 - 4 * kMaxFrameNumber);
  auto render = [&](const std::string& name, const std::string& object, const std::string& frame) {
    const std::string scene = write_scene(
        dir, name + ".json", R"({"width": 32, "height": 16, "objects": [)" + object + "]}");
    const std::string out = dir + "/" + name + ".####.exr";
    const auto r = run_cli("render " + scene + " --quiet --frames " + frame +
                           " --filter box --samples 16 --shutter-offset 0.3 --spatial-samples 4"
                           " --spatial gaussian:sigma=0.5 --out " + out);
    EXPECT_EQ(r.status, 0) << r.err;
    return read_image(frame_path(out, std::stoll(frame)));
  };
  const std::string star = R"({"type": "star", "radius": 12, "spokes": 12, "motion": {"velocity": [4, 0]}, "center": [)";
  const std::string spin = R"({"type": "star", "center": [16, 8], "radius": 12, "spokes": 12, "motion": {"angular_velocity": 0.015625}})";
  const Image a = render("star0", star + "16, 8]}", "0"), b = render("stark", star + x + ", 8]}", k);
  EXPECT_EQ(a.pixels, b.pixels);
  EXPECT_EQ(render("spin", spin, "0").pixels, render("spin", spin, k).pixels);
}

}  // namespace
}  // namespace accumcl
