// `accumcl render`: outputs, the summary, and bad input exiting 2 with one line.
#include "accumcl/error.hpp"
#include "accumcl/frames.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/renderer.hpp"
#include "cli_runner.hpp"
#include "device_fixture.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>

namespace accumcl {
namespace {

using testing::run_cli;
using testing::temp_dir;

const char* kFence = R"({"width": 64, "height": 8, "frames": [0, 2],
  "objects": [{"type": "fence", "period": 8, "position": [0.3, 0],
               "motion": {"velocity": [5, 0], "acceleration": [3, 0]}}]})";

std::string write_scene(const std::string& dir, const std::string& name, const std::string& text) {
  const std::string path = dir + "/" + name;
  std::ofstream(path) << text;
  return path;
}

int count_lines(const std::string& s) {
  int n = 0;
  for (char c : s) n += c == '\n';
  return n;
}

class RenderCli : public testing::DeviceTest {};

TEST_F(RenderCli, WritesEveryFrameAsTheLibraryRendersIt) {
  const std::string dir = temp_dir("render_cli_frames");
  const std::string scene = write_scene(dir, "fence.json", kFence);
  const auto r = run_cli("render '" + scene + "' --out '" + dir +
                         "/f.####.exr' --filter gaussian --samples 16 --weighting importance "
                         "--points sobol --spatial-samples 4 --accum fp32c");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("rendered 3 frames (64x8, 48 passes, 4 spatial samples per pixel)"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("pixel-passes/s"), std::string::npos);

  RenderOptions o;
  o.filter = parse_filter("gaussian");
  o.schedule.samples = 16;
  o.schedule.weighting = Weighting::Importance;
  o.schedule.points = PointSet::Sobol;
  o.spatial_samples = 4;
  o.accum.accum = AccumFormat::Fp32c;
  Renderer renderer(device(), load_scene(scene), o);
  for (int k = 0; k <= 2; ++k) {
    const Image got = read_image(frame_path(dir + "/f.####.exr", k));
    const Image want = renderer.render(k);
    EXPECT_EQ(got.width, 64);
    EXPECT_EQ(got.channels, 1);  // a grey scene renders one channel
    EXPECT_EQ(got.pixels, want.pixels) << "frame " << k;
  }
  // No temporary files left behind.
  int files = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
  EXPECT_EQ(files, 4);
}

TEST_F(RenderCli, FramesFusedQuietAndEightBit) {
  const std::string dir = temp_dir("render_cli_fused");
  const std::string scene = write_scene(dir, "fence.json", kFence);
  const std::string common = "render '" + scene + "' --filter box:width=0.5 --samples 8 --color unorm8 --accum snorm16 --frames 1-2";
  auto a = run_cli(common + " --out '" + dir + "/a.%03d.png'");
  ASSERT_EQ(a.status, 0) << a.err;
  auto b = run_cli(common + " --fused --quiet --out '" + dir + "/b.%03d.png'");
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_EQ(b.out, "");
  EXPECT_EQ(b.err, "");  // stderr is no terminal here: no progress bar either
  EXPECT_FALSE(std::filesystem::exists(dir + "/a.000.png"));
  for (int k = 1; k <= 2; ++k) {
    char n[16];
    std::snprintf(n, sizeof n, ".%03d.png", k);
    EXPECT_EQ(read_image(dir + "/a" + n).pixels, read_image(dir + "/b" + n).pixels) << k;
  }
  // One frame may go to a name without a number.
  auto c = run_cli(common.substr(0, common.size() - 3) + "2 --quiet --out '" + dir + "/one.tif'");
  EXPECT_EQ(c.status, 0) << c.err;
  EXPECT_TRUE(std::filesystem::exists(dir + "/one.tif"));
}

TEST_F(RenderCli, TBufferNeedsEqualWeights) {
  const std::string dir = temp_dir("render_cli_tbuffer");
  const std::string scene = write_scene(dir, "fence.json", kFence);
  auto ok = run_cli("render '" + scene + "' --frames 0 --quiet --hardware tbuffer:4 --samples 4 "
                    "--filter gaussian --weighting importance --out '" + dir + "/t.png'");
  EXPECT_EQ(ok.status, 0) << ok.err;
  auto bad = run_cli("render '" + scene + "' --frames 0 --quiet --hardware tbuffer:4 --samples 4 "
                     "--filter gaussian --out '" + dir + "/t.png'");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--weighting importance"), std::string::npos) << bad.err;
}

// A shutter curve describing the box or the unit triangle renders what
// they render, bit for bit, on the pass, fused, T-buffer and exact paths,
// with --shutter-offset; a curve from a CSV file is the same curve.
TEST_F(RenderCli, ShutterCurvesRenderAsTheFiltersTheyDescribe) {
  const std::string dir = temp_dir("render_cli_curve");
  const std::string scene = write_scene(dir, "fence.json", kFence);
  std::ofstream(dir + "/tri.csv") << "t,weight\n-1,0\n0,1\n1,0\n";
  struct Case {
    std::string filter, curve, options;
  };
  const Case cases[] = {
      {"box", "'curve:points=-0.5/1;0.5/1'", "--samples 8"},
      {"box:width=0.5", "trapezoid:width=0.5", "--samples 8 --fused --shutter-offset 0.25"},
      {"triangle", "'curve:file=" + dir + "/tri.csv'", "--samples 8 --weighting importance --points sobol"},
      {"triangle", "trapezoid:open=0.5,close=0.5,width=2",
       "--samples 4 --weighting importance --hardware tbuffer:4 --shutter-offset -0.5"},
      {"box", "'curve:points=-0.5/1;0.5/1'", "--integrate exact --shutter-offset 0.5"},
  };
  int n = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.curve + " " + c.options);
    const std::string common = "render '" + scene + "' --frames 1 --quiet " + c.options;
    const std::string a = dir + "/a" + std::to_string(n) + ".exr", b = dir + "/b" + std::to_string(n) + ".exr";
    ++n;
    const auto ra = run_cli(common + " --filter " + c.filter + " --out '" + a + "'");
    ASSERT_EQ(ra.status, 0) << ra.err;
    const auto rb = run_cli(common + " --filter " + c.curve + " --out '" + b + "'");
    ASSERT_EQ(rb.status, 0) << rb.err;
    const Image ia = read_image(a), ib = read_image(b);
    EXPECT_EQ(ia.pixels, ib.pixels);
    // Something moved: the frame is not one flat colour.
    EXPECT_NE(*std::min_element(ia.pixels.begin(), ia.pixels.end()),
              *std::max_element(ia.pixels.begin(), ia.pixels.end()));
  }
  // Bad curves are refused before anything is written.
  for (const std::string& bad : {std::string("'curve:points=0/1;0/2'"), "'curve:file=" + dir + "/none.csv'"}) {
    const auto r = run_cli("render '" + scene + "' --frames 1 --quiet --filter " + bad + " --out '" + dir + "/bad.exr'");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/bad.exr"));
  }
}

// A frame number zero-padded to `width` characters as printf's %0*d writes
// it: the sign counts in the width and zeros follow it.
std::string padded(std::int64_t k, std::size_t width) {
  const std::string digits = std::to_string(k < 0 ? -k : k);
  std::string out = k < 0 ? "-" : "";
  while (out.size() + digits.size() < width) out += '0';
  return out + digits;
}

std::set<std::string> file_names(const std::string& dir) {
  std::set<std::string> names;
  for (const auto& e : std::filesystem::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

// Issue 12 #2: wide placeholders once went through a 64-byte buffer, so every
// frame got the same (cut) name. Each frame has its own name at every width
// up to kMaxFramePadding; wider is refused before anything is written.
TEST_F(RenderCli, EveryWidthOfPaddingGivesEachFrameItsOwnName) {
  const std::string dir = temp_dir("render_cli_padding");
  const std::string scene = write_scene(dir, "fence.json", kFence);
  struct Case {
    std::string placeholder;
    std::size_t width;
  };
  const std::size_t max = kMaxFramePadding;
  const std::vector<Case> cases = {{"%064d", 64}, {"%065d", 65}, {"%0100d", 100},
                                   {std::string(64, '#'), 64}, {std::string(70, '#'), 70},
                                   {std::string("%0").append(std::to_string(max)).append("d"), max}, {std::string(max, '#'), max}};
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::string sub = dir + "/w" + std::to_string(i);
    std::filesystem::create_directories(sub);
    const auto r = run_cli("render '" + scene + "' --samples 2 --quiet --frames -1-1 --out '" + sub +
                           "/f." + cases[i].placeholder + ".png'");
    ASSERT_EQ(r.status, 0) << cases[i].placeholder << ": " << r.err;
    std::set<std::string> want;
    for (std::int64_t k = -1; k <= 1; ++k) want.insert("f." + padded(k, cases[i].width) + ".png");
    EXPECT_EQ(file_names(sub), want) << cases[i].placeholder;
  }
  const std::string wider = std::to_string(max + 1);
  const std::vector<std::string> too_wide = {std::string("%0").append(wider).append("d"),
                                             std::string(max + 1, '#'), "%0999999999999999999999d",
                                             std::string("%").append(wider).append("d"),
                                             std::string("%").append(60000, '7').append("d")};
  for (const std::string& p : too_wide) {
    const std::string sub = dir + "/bad";
    std::filesystem::create_directories(sub);
    const auto r = run_cli("render '" + scene + "' --samples 2 --frames 0-1 --out '" + sub + "/f." + p + ".png'");
    EXPECT_EQ(r.status, 2) << p << ": " << r.err;
    EXPECT_EQ(r.err.rfind("accumcl: --out: ", 0), 0u) << p << ": " << r.err;
    EXPECT_NE(r.err.find("at most " + std::to_string(max)), std::string::npos) << r.err.substr(0, 400);
    EXPECT_EQ(count_lines(r.err), 1) << r.err.substr(0, 400);
    EXPECT_LT(r.err.size(), 400u) << r.err.substr(0, 400);  // the pattern echoed short
    EXPECT_TRUE(file_names(sub).empty()) << p;
  }
}

// Issue 12 #5: frame ranges once wrapped int64 (last - first + 1, ++k) and
// ran without end. Frame numbers are at most kMaxFrameNumber (2^36) in
// magnitude and one command renders at most kMaxFramesPerCommand frames,
// from --frames or from the scene; the shutter offset is bounded too.
TEST(RenderCliErrors, FrameRangesAndOffsetsAreBounded) {
  const std::string dir = temp_dir("render_cli_frame_bounds");
  const std::string scene = write_scene(dir, "fence.json", kFence);
  const std::string out = dir + "/out";
  const std::string base = "render '" + scene + "' --samples 2 --out '" + out + "/f.####.exr' ";
  const std::string n = std::to_string(kMaxFrameNumber);
  const std::string count = std::to_string(kMaxFramesPerCommand);
  struct Bad {
    std::string args, option, words;
  };
  const std::vector<Bad> bad = {
      {"--frames 9223372036854775806-9223372036854775807", "--frames", "2^36"},
      {"--frames -9223372036854775808-9223372036854775807", "--frames", "2^36"},
      {"--frames 0-99999999999999999999999", "--frames", "2^36"},
      {"--frames " + n + "-" + std::to_string(kMaxFrameNumber + 1), "--frames", "2^36"},
      {"--frames -" + std::to_string(kMaxFrameNumber + 1), "--frames", "2^36"},
      {"--frames 0-9999999999", "--frames", "more than the " + count},
      {"--frames 0-" + count, "--frames", std::to_string(kMaxFramesPerCommand + 1) + " frames"},
      {"--frames -5-" + std::to_string(kMaxFramesPerCommand - 5), "--frames", "more than the " + count},
      {"--shutter-offset 1e308", "--shutter-offset", "1000000"},
      {"--shutter-offset -1000000.5", "--shutter-offset", "1000000"},
  };
  for (const Bad& b : bad) {
    const auto r = run_cli(base + b.args);
    EXPECT_EQ(r.status, 2) << b.args << ": " << r.err;
    EXPECT_EQ(r.err.rfind("accumcl: " + b.option + ": ", 0), 0u) << b.args << ": " << r.err;
    EXPECT_NE(r.err.find(b.words), std::string::npos) << b.args << ": " << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << b.args << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(out)) << b.args;
  }
  // The scene's own range is counted the same way, naming the file.
  const std::string wide = write_scene(dir, "wide.json", R"({"width": 8, "height": 8, "frames": [0, 9999999999],
    "objects": [{"type": "fence", "period": 4}]})");
  const auto r = run_cli("render '" + wide + "' --samples 2 --out '" + out + "/f.####.exr'");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(r.err.rfind("accumcl: " + wide + ": frames 0-9999999999: ", 0), 0u) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  // At the bounds: the last two frame numbers, and the largest offsets.
  const auto top = run_cli(base + "--quiet --frames " + std::to_string(kMaxFrameNumber - 1) + "-" + n);
  EXPECT_EQ(top.status, 0) << top.err;
  EXPECT_TRUE(std::filesystem::exists(out + "/f." + n + ".exr"));
  EXPECT_TRUE(std::filesystem::exists(out + "/f." + std::to_string(kMaxFrameNumber - 1) + ".exr"));
  for (const char* offset : {"1000000", "-1000000"}) {
    const auto o = run_cli(base + "--quiet --frames 0 --shutter-offset " + offset);
    EXPECT_EQ(o.status, 0) << offset << ": " << o.err;
  }
  EXPECT_EQ(kMaxShutterOffset, 1e6);  // the bound the messages above name
}

TEST(FrameRange, SizeSaturatesInsteadOfWrapping) {
  constexpr std::int64_t lo = INT64_MIN, hi = INT64_MAX;
  EXPECT_EQ((FrameRange{lo, hi}).size(), hi);
  EXPECT_EQ((FrameRange{-1, hi}).size(), hi);
  EXPECT_EQ((FrameRange{0, hi}).size(), hi);  // 2^63 frames: one more than int64 holds
  EXPECT_EQ((FrameRange{1, hi}).size(), hi);  // exactly 2^63 - 1
  EXPECT_EQ((FrameRange{hi - 1, hi}).size(), 2);
  EXPECT_EQ((FrameRange{lo, lo + 2}).size(), 3);
  EXPECT_EQ((FrameRange{5, 4}).size(), 0);
  EXPECT_NO_THROW(check_frame_count({1, kMaxFramesPerCommand}, "frames"));
  EXPECT_THROW(check_frame_count({0, kMaxFramesPerCommand}, "frames"), InputError);
  EXPECT_THROW(check_frame_count({lo, hi}, "frames"), InputError);
}

// Issue 12 #14: a pattern with nothing after its placeholder has no
// extension; the message says so instead of naming ".0000".
TEST(RenderCliErrors, PatternWithoutExtensionSaysSo) {
  const std::string dir = temp_dir("render_cli_noext");
  const std::string scene = write_scene(dir, "fence.json", kFence);
  for (const std::string out : {"x.####", "x.%04d", "x####", "x.####.", "x.png.####", "x.####/y"}) {
    const auto r = run_cli("render '" + scene + "' --frames 0-1 --out '" + dir + "/" + out + "'");
    EXPECT_EQ(r.status, 2) << out << ": " << r.err;
    EXPECT_EQ(r.err.rfind("accumcl: --out: ", 0), 0u) << out << ": " << r.err;
    EXPECT_NE(r.err.find("no image extension"), std::string::npos) << out << ": " << r.err;
    EXPECT_EQ(r.err.find("0000"), std::string::npos) << out << ": " << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << out << ": " << r.err;
  }
  const auto odd = run_cli("render '" + scene + "' --frames 0-1 --out '" + dir + "/x.####.xyz'");
  EXPECT_EQ(odd.status, 2) << odd.err;
  EXPECT_NE(odd.err.find("unknown image extension '.xyz'"), std::string::npos) << odd.err;
}

// Issue 12 #14: a 300-digit value is not echoed whole, and an output name
// that is a directory says so (once "cannot rename ... (Success)").
TEST(RenderCliErrors, MessagesStayShortAndSayWhatIsWrong) {
  const std::string dir = temp_dir("render_cli_messages");
  const std::string scene = write_scene(dir, "fence.json", kFence);
  const std::string digits(300, '9');
  const std::string base = "render '" + scene + "' --frames 0 --out '" + dir + "/x.exr' ";
  for (const std::string& args : {"--samples " + digits, "--samples 1." + digits + "x", "--frames " + digits,
                                  "--frames 0-" + digits, "--filter 'gaussian:sigma=" + digits + "'",
                                  "--filter 'gaussian:sigma=0." + digits + "x'", "--filter 'box:width=1e" + digits + "'",
                                  "--shutter-offset " + digits, "--seed " + digits}) {
    const auto r = run_cli(base + args);
    EXPECT_EQ(r.status, 2) << args.substr(0, 30) << ": " << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << r.err;
    EXPECT_LT(r.err.size(), 240u) << r.err;
    EXPECT_EQ(r.err.find(std::string(41, '9')), std::string::npos) << r.err;
  }
  std::filesystem::create_directories(dir + "/d.exr");
  const auto r = run_cli("render '" + scene + "' --frames 0 --samples 2 --out '" + dir + "/d.exr'");
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("d.exr: is a directory"), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find("Success"), std::string::npos) << r.err;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_TRUE(std::filesystem::is_directory(dir + "/d.exr"));
}

TEST(RenderCliErrors, BadInputExitsTwoWithOneLine) {
  const std::string dir = temp_dir("render_cli_bad");
  const std::string head = R"({"width": 16, "height": 16, "objects": [)";
  struct Bad {
    std::string name, text, expect;
  };
  const std::vector<Bad> bad = {
      {"invalid.json", R"({"width": 16,)", "invalid JSON"},
      {"type.json", head + R"({"type": "teapot"}]})", "objects[0].type: unknown object type"},
      {"period.json", head + R"({"type": "fence", "period": -3}]})",
       "objects[0].period: expected a positive number, got -3"},
      {"spokes.json", head + R"({"type": "wheel", "center": [8, 8], "radius": 6, "spokes": 0}]})",
       "objects[0].spokes: expected an integer >= 1, got 0"},
      {"huge.json", R"({"width": 32768, "height": 32768, "objects": []})", "is too large"},
      {"key.json", head + R"({"type": "fence", "period": 4, "colour": 1}]})",
       "objects[0].colour: unknown key"},
  };
  for (const Bad& b : bad) {
    const std::string scene = write_scene(dir, b.name, b.text);
    const auto r = run_cli("render '" + scene + "' --out '" + dir + "/x.png'");
    EXPECT_EQ(r.status, 2) << b.name << ": " << r.err;
    EXPECT_NE(r.err.find(b.expect), std::string::npos) << b.name << ": " << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << b.name << ": " << r.err;
    EXPECT_EQ(r.err.rfind("accumcl: " + scene + ": ", 0), 0u) << r.err;  // names the file
  }
  const auto missing = run_cli("render '" + dir + "/none.json' --out '" + dir + "/x.png'");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("none.json: no such file"), std::string::npos) << missing.err;

  // Too large for the device even in bands of one row: a row of 1024 RGBA
  // fp64 values needs 32 KiB, more than the 4096 bytes allowed per buffer.
  // (A frame larger than the device's own allocation is rendered in tiles:
  // test_tiling.cpp.)
  const std::string big = write_scene(dir, "big.json", R"({"width": 1024, "height": 16, "objects": []})");
  const auto dev = run_cli("render '" + big + "' --channels 4 --accum fp64 --out '" + dir + "/x.exr'",
                           "ACCUMCL_MAX_ALLOC_BYTES=4096");
  EXPECT_EQ(dev.status, 2) << dev.err;
  EXPECT_NE(dev.err.find("too large for the device even in bands of one row"), std::string::npos) << dev.err;
  EXPECT_EQ(count_lines(dev.err), 1) << dev.err;
  EXPECT_FALSE(std::filesystem::exists(dir + "/x.exr"));

  const std::string fence = write_scene(dir, "fence.json", kFence);
  for (const std::string& args :
       {std::string("--frames 3-1"), std::string("--frames x"), std::string("--transfer gamma"),
        std::string("--samples 0"), std::string("--filter boxx"), std::string("--hardware tbuffer:3")}) {
    const auto r = run_cli("render '" + fence + "' --out '" + dir + "/x.####.png' " + args);
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_EQ(count_lines(r.err), 1) << args << ": " << r.err;
  }
  const auto nonum = run_cli("render '" + fence + "' --out '" + dir + "/x.png'");
  EXPECT_EQ(nonum.status, 2);
  EXPECT_NE(nonum.err.find("frame number"), std::string::npos) << nonum.err;
}

}  // namespace
}  // namespace accumcl
