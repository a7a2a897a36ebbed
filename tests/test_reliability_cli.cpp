// Issue 12's classes that cut across commands: accepted extremes that gave
// wrong results (a fence finer than fp32 resolves, a far shutter offset),
// memory and feedback of very many passes, fp16 overflow, and newcomer
// friction (the comb's note, render's EXR compression, filters' "wrote"
// line, patterns with two runs of '#').
#include "accumcl/error.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/integrator.hpp"
#include "accumcl/renderer.hpp"
#include "cli_runner.hpp"
#include "device_fixture.hpp"
#include "scene_builder.hpp"

#include <gtest/gtest.h>

#include <sys/resource.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numeric>

namespace accumcl {
namespace {

namespace fs = std::filesystem;
using testing::run_cli;
using testing::temp_dir;

std::string write_file(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

std::string g17(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

double mean(const Image& img) {
  return std::accumulate(img.pixels.begin(), img.pixels.end(), 0.0) / double(img.pixels.size());
}

std::string fence_scene(int width, int height, const std::string& period, double angle = 30) {
  return R"({"width": )" + std::to_string(width) + R"(, "height": )" + std::to_string(height) +
         R"(, "objects": [{"type": "fence", "period": )" + period + R"(, "duty": 0.5, "angle": )" +
         std::to_string(angle) + "}]}";
}

// #13: the slat test runs in fp32 on s = x cos a + y sin a <= width + height;
// a period below 256 fp32 steps there is refused naming the field, one at
// the bound renders the duty cycle as the mean (the slats are far finer than
// the samples, which see them at equidistributed phases).
TEST(FencePrecision, PeriodsFinerThanTheBoundAreRefusedAndTheBoundRendersTheDuty) {
  const std::string dir = temp_dir("fence_precision");
  struct Size {
    int width, height;
  };
  for (const Size sz : {Size{64, 8}, Size{1024, 4}}) {
    // One fp32 step at width + height is 2^(floor(log2(w + h)) - 23).
    const double step = std::ldexp(1.0, int(std::floor(std::log2(double(sz.width + sz.height)))) - 23);
    const double bound = 256 * step;
    SCOPED_TRACE(std::to_string(sz.width) + "x" + std::to_string(sz.height));
    for (const std::string& period : {std::string("1e-6"), std::string("1e-46"), std::string("4.9e-324"),
                                     g17(bound * 0.99)}) {
      const std::string scene = write_file(dir + "/fine.json", fence_scene(sz.width, sz.height, period));
      const auto r = run_cli("render '" + scene + "' --out '" + dir + "/fine.exr'");
      EXPECT_EQ(r.status, 2) << period << ": " << r.err;
      EXPECT_NE(r.err.find("objects[0].period: a period of"), std::string::npos) << r.err;
      EXPECT_NE(r.err.find("finer than the renderer resolves"), std::string::npos) << r.err;
      EXPECT_FALSE(fs::exists(dir + "/fine.exr"));
    }
    const std::string scene = write_file(dir + "/bound.json", fence_scene(sz.width, sz.height, g17(bound)));
    const auto r = run_cli("render '" + scene + "' --out '" + dir + "/bound.exr' --quiet");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NEAR(mean(read_image(dir + "/bound.exr")), 0.5, 0.03);
  }
}

// #13: a moving fence far from frame 0: positions are double, the phase is
// reduced in double, so a shift of a whole number of periods renders the
// same image (velocity 2 px/frame, period 8: 10^6 frames are 250000 periods).
TEST(FencePrecision, TheLargestShutterOffsetRendersWhatOffsetZeroDoes) {
  const std::string dir = temp_dir("fence_offset");
  const std::string scene = write_file(dir + "/moving.json", R"({"width": 48, "height": 4,
    "objects": [{"type": "fence", "period": 8, "duty": 0.5, "motion": {"velocity": [2, 0]}}]})");
  const std::string opts = " --filter box --samples 8 --spatial-samples 4 --quiet";
  ASSERT_EQ(run_cli("render '" + scene + "' --out '" + dir + "/zero.exr'" + opts).status, 0);
  for (const char* offset : {"1e6", "-1e6"}) {
    const auto r = run_cli("render '" + scene + "' --out '" + dir + "/far.exr' --shutter-offset " + offset + opts);
    ASSERT_EQ(r.status, 0) << r.err;
    const Image a = read_image(dir + "/zero.exr"), b = read_image(dir + "/far.exr");
    ASSERT_EQ(a.pixels.size(), b.pixels.size());
    double worst = 0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i) worst = std::max(worst, double(std::fabs(a.pixels[i] - b.pixels[i])));
    EXPECT_LT(worst, 1e-5) << offset;
  }
  const auto r = run_cli("render '" + scene + "' --out '" + dir + "/far.exr' --shutter-offset 1.000001e6");
  EXPECT_EQ(r.status, 2) << r.err;
}

// #15: the multi-pass path streams its passes in chunks of kPassChunk: the
// chunks' records are uploaded one at a time, so host memory grows with N
// only by the schedule (tens of bytes a pass), not by the records and the
// queued commands (about 750 bytes a pass once: 6 GB at --samples 1e7).
TEST(ManyPasses, MultiPassMemoryGrowsOnlyByTheSchedule) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer keeps freed memory in quarantine (up to 256 MB): peak RSS says nothing here";
#endif
  const std::string dir = temp_dir("many_passes_memory");
  const std::string scene = write_file(dir + "/tiny.json", R"({"width": 4, "height": 4,
    "objects": [{"type": "fence", "period": 2, "motion": {"velocity": [1, 0]}}]})");
  const auto peak_kib = [] {
    rusage u{};
    getrusage(RUSAGE_CHILDREN, &u);
    return static_cast<double>(u.ru_maxrss);  // the largest child so far, KiB
  };
  const std::string opts = " --spatial-samples 1 --quiet --out '" + dir + "/t.exr'";
  ASSERT_EQ(run_cli("render '" + scene + "' --samples 4096" + opts).status, 0);
  const double small = peak_kib();
  const int n = 200000;
  ASSERT_EQ(run_cli("render '" + scene + "' --samples " + std::to_string(n) + opts).status, 0);
  const double large = peak_kib();
  // 100 bytes a pass (the schedule takes 40) and 16 MiB for the allocator.
  EXPECT_LT((large - small) * 1024, 100.0 * n + 16 * 1048576.0) << small << " KiB, then " << large << " KiB";
}

class ManyPassesRender : public testing::DeviceTest {};

// The chunks give the same frame as one launch of every pass (snorm16 is
// exact: a pass dropped or drawn twice at a chunk's edge would show), on a
// fence that covers every tile and on a small moving star whose frame has
// still tiles (the culled path), and a frame of more than one chunk reports
// its passes as they go.
TEST_F(ManyPassesRender, ChunkedPassesEqualTheFusedKernelAndReportProgress) {
  const std::vector<Scene> scenes = {
      testing::scene(24, 4, {testing::fence(6, 0.5, {0.25, 0}, testing::velocity(3, 0))}),
      testing::scene(64, 32, {testing::star({12, 12}, 8, 6, testing::velocity(2, 0))}, {0.2f, 0.2f, 0.2f})};
  for (const Scene& scene : scenes) {
    SCOPED_TRACE(std::to_string(scene.width) + "x" + std::to_string(scene.height));
    RenderOptions o;
    o.filter = parse_filter("gaussian");
    o.schedule.samples = 2 * kPassChunk + 5;
    o.spatial_samples = 1;
    o.accum.accum = AccumFormat::Snorm16;
    Renderer passes(device(), scene, o);
    o.fused = true;
    Renderer fused(device(), scene, o);

    std::vector<std::pair<std::int64_t, std::int64_t>> seen;
    FrameSink sink;
    Image got;
    sink.store = [&](std::int64_t, Image&& img) { got = std::move(img); };
    sink.passes = [&](std::int64_t frame, std::int64_t frames, std::int64_t done, std::int64_t n) {
      EXPECT_EQ(frame, 0);
      EXPECT_EQ(frames, 1);
      seen.emplace_back(done, n);
    };
    render_frames(passes, {0, 0}, sink);
    EXPECT_EQ(got.pixels, fused.render(0).pixels);
    const std::int64_t n = o.schedule.samples;
    const std::vector<std::pair<std::int64_t, std::int64_t>> want{{0, n}, {kPassChunk, n}, {2 * kPassChunk, n}};
    EXPECT_EQ(seen, want);
  }
}

// #9: fp16 overflow to infinity is the format's, kept; a note counts it.
TEST(AccumOverflow, InfiniteValuesAreCountedInANote) {
  const std::string dir = temp_dir("accum_overflow");
  // Half the values overflow fp16 (65504) once multiplied by 1e6, half do not.
  Image in(4, 4, 3);
  for (std::size_t i = 0; i < in.pixels.size(); ++i) in.pixels[i] = i % 2 ? 0.5f : 0.01f;
  write_image(dir + "/in.exr", in);
  std::size_t want = 0;
  for (float v : in.pixels) want += double(v) * 1e6 > 65504;
  const std::string ops = " load:1:'" + dir + "/in.exr' mult:1e6 return:1:'" + dir + "/out.exr'";
  auto r = run_cli("accum --accum fp16" + ops);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find(std::to_string(want) + " of " + std::to_string(in.pixels.size()) + " values are infinite"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("65504"), std::string::npos) << r.err;
  std::size_t inf = 0;
  for (float v : read_image(dir + "/out.exr").pixels) inf += std::isinf(v);
  EXPECT_EQ(inf, want);
  // No overflow, no note: fp32 holds 5e5, and fp16 holds 0.5 * 1e4.
  r = run_cli("accum --accum fp32" + ops);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("infinite"), std::string::npos) << r.err;
  r = run_cli("accum --accum fp16 load:1:'" + dir + "/in.exr' mult:1e4 return:1:'" + dir + "/out.exr'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("infinite"), std::string::npos) << r.err;
}

// #16: the comb's "--samples N ignored" only when the user gave --samples.
TEST(Friction, CombNoteOnlyWhenSamplesWasGiven) {
  const std::string dir = temp_dir("friction_comb");
  const std::string scene = write_file(dir + "/s.json", fence_scene(16, 4, "4", 0));
  auto r = run_cli("render '" + scene + "' --filter comb --out '" + dir + "/a.exr' --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  r = run_cli("render '" + scene + "' --filter comb --samples 8 --out '" + dir + "/a.exr' --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("--samples 8 ignored"), std::string::npos) << r.err;
  r = run_cli("schedule --filter comb --samples 3");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("--samples 3 ignored"), std::string::npos) << r.err;
}

// #16: render takes --exr-compression as resample does: every lossless
// compression gives the same pixels; a bad word is one line, exit 2.
TEST(Friction, RenderTakesExrCompression) {
  const std::string dir = temp_dir("friction_exr");
  const std::string scene = write_file(dir + "/s.json", fence_scene(64, 16, "8"));
  ASSERT_EQ(run_cli("render '" + scene + "' --out '" + dir + "/zip.exr' --quiet").status, 0);
  const Image want = read_image(dir + "/zip.exr");
  for (const char* c : {"none", "rle", "zips", "zip", "piz"}) {
    const std::string out = dir + "/" + c + ".exr";
    const auto r = run_cli("render '" + scene + "' --out '" + out + "' --exr-compression " + c + " --quiet");
    ASSERT_EQ(r.status, 0) << c << ": " << r.err;
    EXPECT_EQ(read_image(out).pixels, want.pixels) << c;
  }
  // Uncompressed holds every float: 64 x 16 x 1 channel x 4 bytes at least.
  EXPECT_GE(fs::file_size(dir + "/none.exr"), 64u * 16 * 4);
  EXPECT_LT(fs::file_size(dir + "/zip.exr"), fs::file_size(dir + "/none.exr"));
  for (const std::string& bad : {std::string("dwaa"), std::string("b44"), std::string(), std::string(300, 'z')}) {
    const auto r = run_cli("render '" + scene + "' --out '" + dir + "/bad.exr' --exr-compression '" + bad + "'");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("--exr-compression"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_LT(r.err.size(), 200u) << r.err;
  }
}

// #16: filters --csv FILE says where it wrote, as --plot does.
TEST(Friction, FiltersCsvSaysWhereItWrote) {
  const std::string dir = temp_dir("friction_csv");
  const auto r = run_cli("filters --filter box --filter gaussian --csv '" + dir + "/c.csv'");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("wrote " + dir + "/c.csv\n"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir + "/c.csv"));
  // To stdout: the CSV alone.
  const auto s = run_cli("filters --filter box --csv");
  ASSERT_EQ(s.status, 0) << s.err;
  EXPECT_EQ(s.out.find("wrote"), std::string::npos);
}

// #16: a pattern with two or more runs of '#' (and no %d) is refused: only
// the last run was once replaced, every frame writing one name.
TEST(Friction, PatternsWithSeveralRunsOfHashAreRefused) {
  const std::string dir = temp_dir("friction_hash");
  const std::string scene = write_file(dir + "/s.json", fence_scene(8, 2, "4", 0));
  for (const std::string& pattern : {std::string("f.##.####.exr"), std::string("#/f.####.exr"), std::string("a#b#c.exr"), std::string("x.#.#.#.png")}) {
    const auto r = run_cli("render '" + scene + "' --frames 0-1 --out '" + dir + "/" + pattern + "'");
    EXPECT_EQ(r.status, 2) << pattern << ": " << r.err;
    EXPECT_NE(r.err.find("runs of '#'"), std::string::npos) << r.err;
    const auto s = run_cli("resample --in '" + dir + "/in.####.exr' --in-rate 2 --out '" + dir + "/" + pattern +
                           "' --out-rate 1 --filter box");
    EXPECT_EQ(s.status, 2) << pattern << ": " << s.err;
    EXPECT_NE(s.err.find("runs of '#'"), std::string::npos) << s.err;
  }
  // With a %d the '#' are literal; one run is the frame number.
  auto r = run_cli("render '" + scene + "' --frames 0-1 --out '" + dir + "/take#2.%03d.exr' --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir + "/take#2.000.exr"));
  EXPECT_TRUE(fs::exists(dir + "/take#2.001.exr"));
  EXPECT_EQ(frame_path(dir + "/f.###.exr", 7), dir + "/f.007.exr");
  EXPECT_THROW(frame_path("f.##.##.exr", 7), InputError);
}

// docs/reliability.md, "Outputs and interrupts": a full disk mid-write
// removes the temporary file and leaves nothing under the final name, with
// one line and exit status 1. The disk fills at 64 KiB here: the file-size
// limit (RLIMIT_FSIZE, `ulimit -f`) with SIGXFSZ ignored, so that a write
// past it fails with EFBIG as one past a full disk fails with ENOSPC, while
// the frame needs 768 KiB (256 x 256 RGB float, uncompressed). A first run
// without the limit fills the kernel caches, which the limit would refuse.
TEST(OutputFile, AFullDiskMidWriteLeavesNoFileAndOneLine) {
  const std::string dir = temp_dir("full_disk");
  const std::string scene = write_file(dir + "/s.json", R"({"width": 256, "height": 256, "objects": [
    {"type": "star", "center": [128, 128], "radius": 100, "spokes": 5, "color": [1, 0.5, 0.2], "motion": {"angular_velocity": 0.05}}]})");
  const std::string args = "render '" + scene + "' --samples 4 --spatial-samples 1 --quiet --exr-compression none";
  auto r = run_cli(args + " --out '" + dir + "/warm/f.exr'");
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_GT(fs::file_size(dir + "/warm/f.exr"), 700000u);
  // EXR: 768 KiB against 64 KiB; TIFF (float, compressed), PNG and JPEG (8-bit,
  // compressed: 4.5 and 23 KiB) against 1 KiB.
  for (const auto& [ext, kib] :
       std::vector<std::pair<std::string, int>>{{"exr", 64}, {"tif", 1}, {"png", 1}, {"jpg", 1}}) {
    SCOPED_TRACE(ext);
    const std::string limited = "bash -c 'ulimit -f " + std::to_string(kib) + "; trap \"\" XFSZ; exec \"$0\" \"$@\"'";
    const std::string out = dir + "/" + ext;
    fs::create_directories(out);
    r = run_cli(args + " --out '" + out + "/f." + ext + "'", limited);
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(out + "/f." + ext), std::string::npos) << r.err;  // it names the file
    EXPECT_TRUE(fs::is_empty(out)) << fs::directory_iterator(out)->path();
  }
}

}  // namespace
}  // namespace accumcl
