// accumcl resample and bad input frames (issue 12 #9 and #10): a frame of
// another size or channel count, or one that cannot be read, anywhere in the
// sequence fails before any output is written, with one line naming its file;
// a NaN or infinite value in an input frame is named as that input's problem,
// and no output from the first one that needs it onwards is written; a failed
// write leaves no later output behind it. docs/resample.md, "Bad frames".
#include "accumcl/filter.hpp"
#include "accumcl/image_io.hpp"
#include "cli_runner.hpp"

#include <OpenImageIO/imageio.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <string>
#include <vector>

namespace accumcl {
namespace {

namespace fs = std::filesystem;
using testing::run_cli;
using testing::temp_dir;

constexpr int kW = 8, kH = 6;

Image frame_value(int w, int h, int c, std::int64_t j) {
  Image img(w, h, c);
  for (std::size_t i = 0; i < img.pixels.size(); ++i)
    img.pixels[i] = static_cast<float>((j * 7 + static_cast<std::int64_t>(i) * 3) % 17) / 16.0f;
  return img;
}

// Every file in `dir` whose name starts with `prefix` (outputs, temporaries).
std::vector<std::string> files_starting(const std::string& dir, const std::string& prefix) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.rfind(prefix, 0) == 0 || n.find("." + prefix) != std::string::npos) out.push_back(n);
  }
  std::sort(out.begin(), out.end());
  return out;
}

// Writes float values as they are, NaN included (write_image refuses NaN).
void write_exr_raw(const std::string& path, const Image& img) {
  auto out = OIIO::ImageOutput::create(path);
  ASSERT_TRUE(out) << path;
  const OIIO::ImageSpec spec(img.width, img.height, img.channels, OIIO::TypeDesc::FLOAT);
  ASSERT_TRUE(out->open(path, spec)) << out->geterror();
  ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, img.pixels.data())) << out->geterror();
  ASSERT_TRUE(out->close());
}

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

// 40 frames at 40 fps into 2 fps with the triangle: output k uses input
// frames 20k-19 .. 20k+19 that exist (outputs 0, 1, 2).
std::string resample_args(const std::string& dir, const std::string& ext) {
  return "resample --in '" + dir + "/in.####." + ext + "' --in-rate 40 --out '" + dir + "/out.####." + ext +
         "' --out-rate 2 --filter triangle --quiet";
}

void write_sequence(const std::string& dir, const std::string& ext, int frames = 40) {
  for (int j = 0; j < frames; ++j)
    write_image(frame_path(dir + "/in.####." + ext, j), frame_value(kW, kH, 3, j));
}

// #10: a frame of another size early, in the middle or last fails before any
// output is written, naming that frame's file (and the first frame's when
// the first frame is the odd one out); PNG and EXR.
TEST(ResampleBadFrames, WrongSizeAnywhereFailsBeforeAnyOutput) {
  for (const std::string ext : {"png", "exr"})
    for (const int bad : {0, 1, 20, 38, 39}) {
      SCOPED_TRACE(ext + " bad frame " + std::to_string(bad));
      const std::string dir = temp_dir("resample_bad_size_" + ext + std::to_string(bad));
      write_sequence(dir, ext);
      const std::string path = frame_path(dir + "/in.####." + ext, bad);
      write_image(path, frame_value(kW + 1, kH, 3, bad));
      const auto r = run_cli(resample_args(dir, ext));
      EXPECT_EQ(r.status, 2) << r.err;
      EXPECT_EQ(lines(r.err), 1) << r.err;
      // Frame 0 odd: frame 1 is the first that differs from it; both are named.
      const std::string named = bad == 0 ? frame_path(dir + "/in.####." + ext, 1) : path;
      EXPECT_NE(r.err.find(named), std::string::npos) << r.err;
      EXPECT_NE(r.err.find(bad == 0 ? "is 8x6 with 3 channels" : "is 9x6 with 3 channels"), std::string::npos)
          << r.err;
      EXPECT_TRUE(files_starting(dir, "out").empty()) << r.err;
    }
}

// #10: another channel count (grey among RGB, RGBA among RGB, more than 4
// channels) or a file that is no image, anywhere: the same.
TEST(ResampleBadFrames, WrongChannelsOrUnreadableFailsBeforeAnyOutput) {
  struct Case {
    std::string ext;
    int bad;
    int channels;  // 0: the file is not an image
    std::string word;
  };
  const std::vector<Case> cases = {
      {"png", 2, 1, "1 channel"},  {"exr", 21, 4, "4 channels"}, {"exr", 39, 5, "5 channels"},
      {"exr", 0, 5, "5 channels"}, {"png", 25, 0, "cannot read"}, {"exr", 39, 0, "cannot read"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.ext + " frame " + std::to_string(c.bad) + " " + c.word);
    const std::string dir = temp_dir("resample_bad_ch_" + c.ext + std::to_string(c.bad));
    write_sequence(dir, c.ext);
    const std::string path = frame_path(dir + "/in.####." + c.ext, c.bad);
    if (c.channels > 0) {
      write_image(path, frame_value(kW, kH, c.channels, c.bad));
    } else {
      std::ofstream(path, std::ios::binary | std::ios::trunc) << "not an image at all";
    }
    const auto r = run_cli(resample_args(dir, c.ext));
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(path), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.word), std::string::npos) << r.err;
    EXPECT_TRUE(files_starting(dir, "out").empty()) << r.err;
  }
}

// The triangle's weights of output k (the definition: h(t) = 1 - |t| at
// t = (j/40 - k/2) * 2 over the frames 0..39, normalised to sum 1).
std::vector<double> reference_output(std::int64_t k, int frames, int channels) {
  std::vector<double> acc(static_cast<std::size_t>(kW) * kH * channels, 0.0);
  double sum = 0;
  for (int j = 0; j < frames; ++j) {
    const double t = (j / 40.0 - k / 2.0) * 2.0;
    const double h = std::max(0.0, 1.0 - std::abs(t));
    if (h == 0) continue;
    sum += h;
    const Image img = frame_value(kW, kH, channels, j);
    for (std::size_t i = 0; i < acc.size(); ++i) acc[i] += h * img.pixels[i];
  }
  for (double& v : acc) v /= sum;
  return acc;
}

// #9: NaN or an infinity in an input frame is named as that input's problem
// (its file, the count, where the first lies), exit 2; the outputs whose
// inputs all come before it are written (and right), none from the first
// output that needs it onwards.
TEST(ResampleBadFrames, NonFiniteInputIsNamedAndStopsTheRun) {
  struct Case {
    int bad;
    float value;
    std::string word;
    std::set<std::int64_t> written;  // output k is written when all its taps (<= 20k + 19) precede `bad`
  };
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  const std::vector<Case> cases = {
      {0, nan, "1 NaN value(s), the first at x 3, y 2, channel 1", {}},
      {20, nan, "1 NaN value(s), the first at x 3, y 2, channel 1", {0}},
      {19, -inf, "1 infinite value(s), the first at x 3, y 2, channel 1", {}},
      {39, inf, "1 infinite value(s)", {0}},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE("bad frame " + std::to_string(c.bad) + " " + c.word);
    const std::string dir = temp_dir("resample_nan_" + std::to_string(c.bad));
    write_sequence(dir, "exr");
    const std::string path = frame_path(dir + "/in.####.exr", c.bad);
    Image img = frame_value(kW, kH, 3, c.bad);
    img.at(3, 2, 1) = c.value;
    write_exr_raw(path, img);
    const auto r = run_cli(resample_args(dir, "exr"));
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find("input frame " + std::to_string(c.bad) + " (" + path + ")"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.word), std::string::npos) << r.err;
    std::vector<std::string> expected;
    for (std::int64_t k : c.written) expected.push_back(fs::path(frame_path(dir + "/out.####.exr", k)).filename());
    EXPECT_EQ(files_starting(dir, "out"), expected) << r.err;
    for (std::int64_t k : c.written) {
      const Image o = read_image(frame_path(dir + "/out.####.exr", k));
      const std::vector<double> ref = reference_output(k, 40, 3);
      ASSERT_EQ(o.pixels.size(), ref.size());
      for (std::size_t i = 0; i < ref.size(); ++i) ASSERT_NEAR(o.pixels[i], ref[i], 1e-6) << i;
    }
  }
  // Two NaNs and an infinity: counted apart.
  const std::string dir = temp_dir("resample_nan_counts");
  write_sequence(dir, "exr");
  Image img = frame_value(kW, kH, 3, 30);
  img.at(5, 4, 0) = nan;
  img.at(6, 4, 2) = nan;
  img.at(7, 5, 1) = inf;
  write_exr_raw(frame_path(dir + "/in.####.exr", 30), img);
  const auto r = run_cli(resample_args(dir, "exr"));
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("holds 2 NaN and 1 infinite value(s), the first at x 5, y 4, channel 0"), std::string::npos)
      << r.err;
}

// A write that fails (the output's name is taken by a directory) stops the
// run: the outputs before it stay, none after it is written, exit 1.
TEST(ResampleBadFrames, FailedWriteLeavesNoLaterOutput) {
  const std::string dir = temp_dir("resample_write_fails");
  // 100 frames at 40 fps into 2 fps: outputs 0..4.
  write_sequence(dir, "png", 100);
  fs::create_directories(frame_path(dir + "/out.####.png", 2));
  const auto r = run_cli(resample_args(dir, "png"));
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(frame_path(dir + "/out.####.png", 2)), std::string::npos) << r.err;
  const std::vector<std::string> expected = {"out.0000.png", "out.0001.png", "out.0002.png"};
  EXPECT_EQ(files_starting(dir, "out"), expected) << r.err;
  EXPECT_TRUE(fs::is_directory(frame_path(dir + "/out.####.png", 2)));
}

}  // namespace
}  // namespace accumcl
