// Writing frames (issue 28): the encoder options change the files, never the
// pixels; --exr-half gives back every 8-bit value; FrameWriter writes the
// frames in the order pushed while it encodes several at once, and a Ctrl-C
// leaves the frames written so far, complete, and none queued behind them.
#include "accumcl/error.hpp"
#include "accumcl/frame_writer.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/output_file.hpp"
#include "cli_runner.hpp"

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <thread>
#include <vector>

namespace accumcl {
namespace {

namespace fs = std::filesystem;
using testing::run_cli;
using testing::slurp;
using testing::temp_dir;

std::string write_file(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
  return path;
}

// A blurred star, wheel and fence over a grey background, 3 channels: values
// all over [0, 1] and a few outside it after the Catmull-Rom's lobes.
const char* kScene = R"({"width": 80, "height": 48, "frames": [0, 2], "background": [0.2, 0.3, 0.4],
  "objects": [
    {"type": "fence", "period": 12, "duty": 0.4, "color": [0.9, 0.1, 0.5], "motion": {"velocity": [3, 0]}},
    {"type": "star", "center": [40, 24], "radius": 20, "spokes": 9, "color": [1, 1, 0.3],
     "motion": {"angular_velocity": 0.04}},
    {"type": "wheel", "center": [20, 24], "radius": 14, "spokes": 5, "spoke_width": 3, "rim_width": 2,
     "color": [0.1, 0.8, 0.2], "motion": {"velocity": [2, 1], "angular_velocity": -0.03}}]})";

// What an 8-bit output holds for a float frame, by its definition
// (quantize_unorm8: clamp to [0, 1], round to nearest), as read_image gives
// it back (k * (1/255), image_io.hpp).
std::vector<float> as_8bit(const std::vector<float>& v) {
  std::vector<float> q(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) q[i] = static_cast<float>(quantize_unorm8(v[i])) * (1.0f / 255.0f);
  return q;
}

// Every format and every encoder setting gives back the pixels the frame
// holds: float files the floats (an uncompressed EXR stores each float's
// 32 bits), 8-bit files their quantised values, whatever the compression,
// the zlib level or the number of writer threads.
TEST(FrameOutput, EveryFormatAndCompressionKeepsThePixels) {
  const std::string dir = temp_dir("frame_output_pixels");
  const std::string scene = write_file(dir + "/s.json", kScene);
  const std::string base = "render '" + scene + "' --samples 6 --filter catmull-rom --quiet --frames 0-2 ";
  auto r = run_cli(base + "--out '" + dir + "/ref.####.exr' --exr-compression none --write-threads 1");
  ASSERT_EQ(r.status, 0) << r.err;
  std::vector<std::vector<float>> want;
  for (int k = 0; k < 3; ++k) want.push_back(read_image(frame_path(dir + "/ref.####.exr", k)).pixels);
  ASSERT_EQ(want[0].size(), 80u * 48 * 3);
  // The frames differ, and some values lie outside [0, 1]: a float file
  // that clamped, or wrote one frame for another, would show.
  EXPECT_NE(want[0], want[1]);
  EXPECT_TRUE(std::any_of(want[0].begin(), want[0].end(), [](float v) { return v < 0 || v > 1; }));

  struct Case {
    std::string options, ext;
    bool eight;
  };
  std::vector<Case> cases;
  for (const char* c : {"none", "rle", "zips", "zip", "piz"})
    cases.push_back({std::string("--exr-compression ") + c + " --write-threads 3", "exr", false});
  cases.push_back({"--write-threads 1", "exr", false});  // the default compression
  cases.push_back({"", "tif", false});
  for (int level : {0, 1, 2, 6, 9}) cases.push_back({"--png-level " + std::to_string(level) + " --write-threads 2", "png", true});
  cases.push_back({"", "ppm", true});
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Case& c = cases[i];
    SCOPED_TRACE(c.ext + " " + c.options);
    const std::string pattern = dir + "/c" + std::to_string(i) + ".####." + c.ext;
    r = run_cli(base + "--out '" + pattern + "' " + c.options);
    ASSERT_EQ(r.status, 0) << r.err;
    for (int k = 0; k < 3; ++k) {
      const std::vector<float> got = read_image(frame_path(pattern, k)).pixels;
      EXPECT_EQ(got, c.eight ? as_8bit(want[k]) : want[k]) << "frame " << k;
    }
  }
  // The levels make other files: 0 stores, 9 is the smallest.
  EXPECT_GT(fs::file_size(frame_path(dir + "/c7.####.png", 0)), fs::file_size(frame_path(dir + "/c11.####.png", 0)));
}

// --exr-half: each 8-bit value k, as the colour buffer RETURNs it (k/255 in
// float), reads back from a half-float EXR as the same k: all 256 of them,
// in every channel layout, through the file. (Half floats have 11
// significant bits: the step below 1 is 2^-11, a quarter of the 1/510 that
// rounding to 8 bits allows.)
TEST(FrameOutput, ExrHalfGivesBackEvery8BitValue) {
  const std::string dir = temp_dir("frame_output_half");
  for (int channels = 1; channels <= 4; ++channels) {
    SCOPED_TRACE(channels);
    Image img(256, 1, channels);
    for (int k = 0; k < 256; ++k)
      for (int c = 0; c < channels; ++c) img.at(k, 0, c) = static_cast<float>((k + 37 * c) % 256) * (1.0f / 255.0f);
    WriteOptions half;
    half.exr_half = true;
    for (const char* compression : {"none", "zip", "piz"}) {
      half.exr_compression = compression;
      const std::string path = dir + "/h" + std::to_string(channels) + compression + ".exr";
      write_image(path, img, half);
      const ImageSpec spec = read_image_spec(path);
      EXPECT_EQ(spec.bits, 16);  // stored as half
      EXPECT_TRUE(spec.is_float);
      const Image back = read_image(path);
      ASSERT_EQ(back.pixels.size(), img.pixels.size());
      for (int k = 0; k < 256; ++k)
        for (int c = 0; c < channels; ++c)
          ASSERT_EQ(quantize_unorm8(back.at(k, 0, c)), (k + 37 * c) % 256) << "k " << k << " channel " << c;
    }
  }
  // Half is what makes it lossy elsewhere: a float between two 8-bit values
  // comes back rounded (so the command keeps it to --color unorm8).
  Image odd(1, 1, 1, 0.1234567f);
  WriteOptions half;
  half.exr_half = true;
  write_image(dir + "/odd.exr", odd, half);
  EXPECT_NE(read_image(dir + "/odd.exr").pixels[0], 0.1234567f);
}

// The command: a --color unorm8 render written with --exr-half holds the
// frame's 8-bit values, those of the same render to PNG, in half the bytes
// of the float EXR, about.
TEST(FrameOutput, ExrHalfRenderReadsBackAsTheEightBitFrame) {
  const std::string dir = temp_dir("frame_output_half_cli");
  const std::string scene = write_file(dir + "/s.json", kScene);
  const std::string base = "render '" + scene + "' --samples 8 --color unorm8 --frames 1 --quiet ";
  auto r = run_cli(base + "--out '" + dir + "/f.png'");
  ASSERT_EQ(r.status, 0) << r.err;
  r = run_cli(base + "--out '" + dir + "/h.exr' --exr-half --exr-compression none");
  ASSERT_EQ(r.status, 0) << r.err;
  r = run_cli(base + "--out '" + dir + "/f.exr' --exr-compression none");
  ASSERT_EQ(r.status, 0) << r.err;
  const Image png = read_image(dir + "/f.png"), half = read_image(dir + "/h.exr"), full = read_image(dir + "/f.exr");
  ASSERT_EQ(half.pixels.size(), png.pixels.size());
  std::set<int> values;
  for (std::size_t i = 0; i < png.pixels.size(); ++i) {
    ASSERT_EQ(quantize_unorm8(half.pixels[i]), quantize_unorm8(png.pixels[i])) << i;
    ASSERT_EQ(quantize_unorm8(full.pixels[i]), quantize_unorm8(png.pixels[i])) << i;
    // The float frame is 8-bit already: every value some k/255.
    ASSERT_EQ(full.pixels[i], static_cast<float>(quantize_unorm8(full.pixels[i])) * (1.0f / 255.0f)) << i;
    values.insert(quantize_unorm8(png.pixels[i]));
  }
  EXPECT_GT(values.size(), 30u);  // a blurred frame, not a few flat colours
  // 2 bytes a value instead of 4, beside the same header of about 1 kB.
  EXPECT_LT(fs::file_size(dir + "/h.exr") * 100, fs::file_size(dir + "/f.exr") * 55);
}

// Bad values: one line naming the option, exit 2, nothing written.
TEST(FrameOutput, BadWriteOptionsExitTwoWithOneLine) {
  const std::string dir = temp_dir("frame_output_bad");
  const std::string scene = write_file(dir + "/s.json", kScene);
  const std::string base = "render '" + scene + "' --samples 2 --frames 0 ";
  struct Bad {
    std::string args, words;
  };
  const std::vector<Bad> bad = {
      {"--out '" + dir + "/o.png' --png-level 10", "--png-level: expected a whole number from 0 to 9"},
      {"--out '" + dir + "/o.png' --png-level -1", "--png-level"},
      {"--out '" + dir + "/o.png' --png-level x", "--png-level: expected a whole number from 0 to 9"},
      {"--out '" + dir + "/o.png' --png-level ''", "--png-level"},
      {"--out '" + dir + "/o.png' --png-level 1e1", "--png-level"},
      {"--out '" + dir + "/o.exr' --exr-half", "--exr-half: the colour buffer is fp32"},
      {"--out '" + dir + "/o.png' --exr-half --color unorm8", "--exr-half: --out " + dir + "/o.png is not an EXR file"},
      {"--out '" + dir + "/o.exr' --exr-half --color unorm8 --integrate exact", "--exr-half: --integrate exact"},
      {"--out '" + dir + "/o.exr' --write-threads 17", "--write-threads"},
      {"--out '" + dir + "/o.exr' --write-threads -2", "--write-threads"},
  };
  for (const Bad& b : bad) {
    SCOPED_TRACE(b.args);
    const auto r = run_cli(base + b.args);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(b.words), std::string::npos) << r.err;
    EXPECT_LT(r.err.size(), 240u) << r.err;
  }
  EXPECT_FALSE(fs::exists(dir + "/o.png"));
  EXPECT_FALSE(fs::exists(dir + "/o.exr"));
  // A level for a file that is not a PNG is a note, and the render goes on.
  const auto r = run_cli(base + "--out '" + dir + "/n.exr' --png-level 3 --quiet");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("--png-level: --out " + dir + "/n.exr is not a PNG file"), std::string::npos) << r.err;
}

// The frames on disk are always the first ones pushed, although the workers
// encode several at once: frame 0, the dearest to encode by far (1080p of
// noise, zips), is pushed first and five cheap ones behind it, which are
// encoded long before it; a watcher lists the folder all along and never
// sees a frame before every one ahead of it. (Without the turn, frames 1-5
// were on disk about half a second before frame 0.)
TEST(FrameOutput, FramesAppearInTheOrderPushed) {
  const std::string dir = temp_dir("frame_output_order");
  Image big(1920, 1080, 3);
  std::uint32_t x = 12345;
  for (float& v : big.pixels) v = static_cast<float>((x = x * 1664525u + 1013904223u) >> 8) * 0x1p-24f;
  WriteOptions slow;
  slow.exr_compression = "zips";
  std::atomic<bool> done{false};
  std::vector<std::string> violations;
  int listings = 0;
  std::thread watcher([&] {
    while (!done) {
      std::set<int> present;
      std::error_code ec;
      for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.size() == 10 && name[0] == 'f') present.insert(name[2] - '0');  // f.K.exr... names below
      }
      for (int k : present)
        if (k > 0 && !present.count(k - 1)) violations.push_back("frame " + std::to_string(k) + " before " + std::to_string(k - 1));
      ++listings;
      std::this_thread::sleep_for(std::chrono::microseconds(300));
    }
  });
  {
    FrameWriter writer(3, 6);
    writer.push({{dir + "/f.0.ex.exr", big, slow}});
    for (int k = 1; k <= 5; ++k) writer.push({{dir + "/f." + std::to_string(k) + ".ex.exr", Image(8, 8, 3, 0.5f), slow}});
    writer.finish();
    EXPECT_GT(writer.busy_seconds(), 0.0);
  }
  done = true;
  watcher.join();
  EXPECT_TRUE(violations.empty()) << violations.front();
  EXPECT_GT(listings, 10);
  for (int k = 0; k <= 5; ++k) EXPECT_TRUE(fs::exists(dir + "/f." + std::to_string(k) + ".ex.exr")) << k;
  EXPECT_EQ(read_image(dir + "/f.0.ex.exr").pixels, big.pixels);
}

// A failed write is rethrown, and the frames pushed after it are not
// written; those before it are.
TEST(FrameOutput, AFailedWriteStopsTheFramesBehindIt) {
  const std::string dir = temp_dir("frame_output_fail");
  FrameWriter writer(2, 4);
  writer.push({{dir + "/a.exr", Image(4, 4, 1, 0.5f), {}}});
  Image nan(4, 4, 1, 0.5f);
  nan.pixels[3] = std::nanf("");
  bool thrown = false;
  try {
    writer.push({{dir + "/b.exr", nan, {}}});
    writer.push({{dir + "/c.exr", Image(4, 4, 1, 0.5f), {}}});
    writer.finish();
  } catch (const IoError& e) {
    thrown = true;
    EXPECT_NE(std::string(e.what()).find("b.exr: refusing to write an image that holds NaN"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(thrown);
  EXPECT_TRUE(fs::exists(dir + "/a.exr"));
  EXPECT_FALSE(fs::exists(dir + "/b.exr"));
  EXPECT_FALSE(fs::exists(dir + "/c.exr"));
}

// Ctrl-C while frames are queued behind the one being written: every write
// pauses 300 ms once its file is complete (ACCUMCL_TEST_WRITE_PAUSE_MS) and
// the frames render far faster, so the writer's queue is full (four threads,
// eight frames) when the signal comes. The frame being written is finished,
// none of those queued is written, and the frames on disk are frames 0 to
// n-1, each complete: no temporary file, no gap.
TEST(FrameOutput, CtrlCWithFramesQueuedLeavesThePrefixWritten) {
  const std::string dir = temp_dir("frame_output_interrupt");
  const std::string scene = write_file(dir + "/s.json", R"({"width": 64, "height": 48, "frames": [0, 199],
    "objects": [{"type": "wheel", "center": [32, 24], "radius": 20, "spokes": 6, "spoke_width": 3, "rim_width": 3,
                 "motion": {"angular_velocity": 0.05}}]})");
  const std::string out = dir + "/out";
  ::setenv("ACCUMCL_TEST_WRITE_PAUSE_MS", "300", 1);
  const pid_t pid = testing::spawn_with_default_signals(
      {ACCUMCL_CLI_PATH, "render", scene, "--out", out + "/w.####.exr", "--samples", "2", "--spatial-samples", "1",
       "--write-threads", "4", "--quiet"},
      dir + "/err");
  ::unsetenv("ACCUMCL_TEST_WRITE_PAUSE_MS");
  ASSERT_GT(pid, 0);
  // The moment: the third frame's write under way (its temporary file there).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  int finished = 0;
  for (;;) {
    int temps = 0;
    finished = 0;
    std::error_code ec;
    for (fs::directory_iterator it(out, ec), end; !ec && it != end; it.increment(ec))
      (it->path().filename().string().find(".tmp") != std::string::npos ? temps : finished) += 1;
    if (temps > 0 && finished >= 2) {
      EXPECT_EQ(temps, 1) << "one frame is written at a time";
      break;
    }
    int status = 0;
    ASSERT_NE(::waitpid(pid, &status, WNOHANG), pid) << "ended before the signal: " << slurp(dir + "/err");
    ASSERT_LT(std::chrono::steady_clock::now(), deadline) << "no write was seen";
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  const std::string err = slurp(dir + "/err");
  ASSERT_TRUE(WIFEXITED(status)) << "killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 130) << err;
  EXPECT_EQ(err, "accumcl: interrupted by SIGINT: the outputs already written are complete\n");
  std::set<std::string> names;
  for (const fs::directory_entry& e : fs::directory_iterator(out)) names.insert(e.path().filename().string());
  // The write under way, and nothing after it.
  ASSERT_EQ(names.size(), static_cast<std::size_t>(finished + 1)) << err;
  int k = 0;
  for (const std::string& name : names) {
    EXPECT_EQ(name, fs::path(frame_path("w.####.exr", k)).string()) << "not the first frames";
    const Image img = read_image(out + "/" + name);
    EXPECT_EQ(img.width, 64);
    EXPECT_EQ(img.height, 48);
    ++k;
  }
}

}  // namespace
}  // namespace accumcl
