// accumcl resample against an independent implementation: ffmpeg's tmix.
//
// tmix=frames=K:weights='w1 ... wK' mixes a trailing window: the output at
// input frame n is sum_i w_i * frame(n-K+i) / sum w (w1 on the oldest frame),
// the first frame repeated to fill the window, 8-bit results rounded and
// clipped. A centred filter of K = 2h+1 taps around input frame c is therefore
// tmix's output at n = c + h: output k of `accumcl resample` (centred at input
// frame ratio*k) is tmix's output n = ratio*k + h, kept by
// select='eq(mod(n, ratio), h)' with -fps_mode passthrough. The repeated first
// frame is `--edges clamp`. The sequence is N = ratio*M + h + 1 frames long, so
// tmix's last kept window (k = M) is complete and accumcl's default output
// range (centres within the input) is 0..M too.
#include "accumcl/filter.hpp"
#include "accumcl/image_io.hpp"
#include "cli_runner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>

namespace accumcl {
namespace {

namespace fs = std::filesystem;

bool have_ffmpeg() { return std::system("command -v ffmpeg >/dev/null 2>&1") == 0; }

void compare_with_tmix(const std::string& name, const std::string& filter_spec, int ratio,
                       int channels, int outputs_m) {
  if (!have_ffmpeg()) GTEST_SKIP() << "ffmpeg is not installed (make deps installs it); tmix oracle skipped";
  SCOPED_TRACE(name);
  const auto filter = parse_filter(filter_spec);
  // The taps: input offsets d with |d / ratio| <= R and h(d / ratio) != 0.
  std::vector<double> weights;
  int h = 0;
  for (int d = -10 * ratio; d <= 10 * ratio; ++d) {
    const double t = static_cast<double>(d) / ratio;
    if (std::abs(t) <= filter->radius() && filter->evaluate(t) != 0) {
      weights.push_back(filter->evaluate(t));
      h = std::max(h, std::abs(d));
    }
  }
  ASSERT_EQ(static_cast<int>(weights.size()), 2 * h + 1);
  ASSERT_LT(h, ratio);  // one select residue per output
  std::string wtext;
  for (double w : weights) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%s%.17g", wtext.empty() ? "" : " ", w);
    wtext += buf;
  }

  const std::string dir = testing::temp_dir("resample_ffmpeg_" + name);
  const int frames = ratio * outputs_m + h + 1;
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> q(0, 255);
  for (int j = 0; j < frames; ++j) {
    Image img(24, 10, channels);
    for (float& v : img.pixels) v = q(rng) / 255.0f;
    write_image(frame_path(dir + "/in.%04d.png", j), img);
  }
  const std::string vf = "tmix=frames=" + std::to_string(weights.size()) + ":weights='" + wtext +
                         "',select='eq(mod(n\\," + std::to_string(ratio) + ")\\," +
                         std::to_string(h) + ")'";
  const std::string ff = "ffmpeg -nostdin -v error -y -framerate " + std::to_string(ratio) +
                         " -start_number 0 -i '" + dir + "/in.%04d.png' -vf \"" + vf +
                         "\" -fps_mode passthrough -start_number 0 '" + dir + "/ff.%04d.png'";
  ASSERT_EQ(std::system(ff.c_str()), 0) << ff;

  const auto r = testing::run_cli("resample --in '" + dir + "/in.####.png' --in-rate " +
                                  std::to_string(ratio) + " --out '" + dir +
                                  "/ac.####.png' --out-rate 1 --filter " + filter_spec +
                                  " --edges clamp --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  int equal = 0, total = 0;
  for (int k = 0; k <= outputs_m; ++k) {
    const Image a = read_image(frame_path(dir + "/ac.####.png", k));
    const Image b = read_image(frame_path(dir + "/ff.%04d.png", k));
    ASSERT_EQ(a.pixels.size(), b.pixels.size());
    for (std::size_t i = 0; i < a.pixels.size(); ++i) {
      const long da = std::lround(a.pixels[i] * 255.0f), db = std::lround(b.pixels[i] * 255.0f);
      ASSERT_LE(std::abs(da - db), 1) << "output " << k << " value " << i;
      equal += da == db;
      ++total;
    }
  }
  EXPECT_FALSE(fs::exists(frame_path(dir + "/ac.####.png", outputs_m + 1)));
  EXPECT_FALSE(fs::exists(frame_path(dir + "/ff.%04d.png", outputs_m + 1)));
  // Rounding differences only: most values agree exactly.
  EXPECT_GT(equal, total * 3 / 4);
}

TEST(ResampleFfmpeg, TriangleRatio10Rgb) { compare_with_tmix("tri10", "triangle", 10, 3, 4); }
TEST(ResampleFfmpeg, TriangleRatio4Gray) { compare_with_tmix("tri4", "triangle", 4, 1, 6); }
TEST(ResampleFfmpeg, GaussianRatio8Rgb) {
  compare_with_tmix("gauss8", "gaussian:sigma=0.25,radius=0.75", 8, 3, 4);
}

}  // namespace
}  // namespace accumcl
