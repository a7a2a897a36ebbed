// --skip-existing (render, resample): the frames already on disk that read
// back whole at the right size are left alone; missing, truncated and
// other-sized ones are made again, equal to a run from scratch.
#include "accumcl/image_io.hpp"
#include "cli_runner.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace accumcl {
namespace {

namespace fs = std::filesystem;
using testing::run_cli;
using testing::slurp;
using testing::temp_dir;

const char* kFence = R"({"width": 40, "height": 6, "frames": [0, 5],
  "objects": [{"type": "fence", "period": 8, "motion": {"velocity": [3, 0]}}]})";

// Damages a finished sequence in every way --skip-existing must see: frame
// `marked` replaced by a valid image of the right size (a frame to keep: it
// holds 0.25 everywhere, no render does), `truncated` cut short, `resized`
// the wrong size, `removed` gone.
struct Damage {
  std::int64_t marked, truncated, resized, removed;
};
// Returns the marked frame as it reads back (0.25 in an 8-bit file is 64/255).
std::vector<float> damage(const std::string& pattern, const Image& like, const Damage& d) {
  write_image(frame_path(pattern, d.marked), Image(like.width, like.height, like.channels, 0.25f));
  const std::string t = frame_path(pattern, d.truncated);
  fs::resize_file(t, fs::file_size(t) / 2);
  write_image(frame_path(pattern, d.resized), Image(like.width + 1, like.height, like.channels, 0.5f));
  fs::remove(frame_path(pattern, d.removed));
  return read_image(frame_path(pattern, d.marked)).pixels;
}

void expect_resumed(const std::string& pattern, const std::string& fresh, std::int64_t first, std::int64_t last,
                    const Damage& d, const std::vector<float>& marked) {
  for (std::int64_t k = first; k <= last; ++k) {
    SCOPED_TRACE("frame " + std::to_string(k));
    const Image got = read_image(frame_path(pattern, k));
    const Image want = read_image(frame_path(fresh, k));
    if (k == d.marked) {
      EXPECT_EQ(got.pixels, marked) << "a present frame was redone";
    } else {
      EXPECT_EQ(got.width, want.width);
      EXPECT_EQ(got.pixels, want.pixels);
    }
  }
  for (const fs::directory_entry& e : fs::directory_iterator(fs::path(pattern).parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(ResumeCli, RenderSkipsTheFramesPresentAndRedoesTheRest) {
  const std::string dir = temp_dir("resume_render");
  const std::string scene = dir + "/fence.json";
  std::ofstream(scene) << kFence;
  const std::string opts = " --samples 4 --filter box --spatial-samples 4";
  for (const char* ext : {"exr", "png"}) {
    SCOPED_TRACE(ext);
    const std::string fresh = dir + "/fresh_" + ext + "/f.####." + ext;
    const std::string out = dir + "/out_" + ext + "/f.####." + ext;
    ASSERT_EQ(run_cli("render '" + scene + "' --out '" + fresh + "' --quiet" + opts).status, 0);
    ASSERT_EQ(run_cli("render '" + scene + "' --out '" + out + "' --quiet" + opts).status, 0);
    const Damage d{1, 2, 3, 5};
    const std::vector<float> marked = damage(out, read_image(frame_path(fresh, 0)), d);
    const auto r = run_cli("render '" + scene + "' --out '" + out + "' --skip-existing" + opts);
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("skipped 3 frames already present (--skip-existing)"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("rendered 3 frames"), std::string::npos) << r.out;
    // The truncated and the other-sized frame are named as they are redone.
    EXPECT_NE(r.err.find(frame_path(out, 2) + " does not read back whole"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(frame_path(out, 3) + " does not read back whole"), std::string::npos) << r.err;
    expect_resumed(out, fresh, 0, 5, d, marked);
    // Nothing left to do: every frame skipped, still exit 0.
    const auto again = run_cli("render '" + scene + "' --out '" + out + "' --skip-existing" + opts);
    ASSERT_EQ(again.status, 0) << again.err;
    EXPECT_NE(again.out.find("skipped 6 frames"), std::string::npos) << again.out;
  }
  // Without the flag every frame is rendered again (the marked one too).
  const std::string out = dir + "/out_exr/f.####.exr";
  ASSERT_EQ(run_cli("render '" + scene + "' --out '" + out + "' --quiet" + opts).status, 0);
  EXPECT_EQ(read_image(frame_path(out, 1)).pixels, read_image(frame_path(dir + "/fresh_exr/f.####.exr", 1)).pixels);
}

TEST(ResumeCli, ResampleSkipsTheOutputsPresentAndRedoesTheRest) {
  const std::string dir = temp_dir("resume_resample");
  const std::string scene = dir + "/fence.json";
  std::ofstream(scene) << R"({"width": 40, "height": 6, "frames": [0, 23],
    "objects": [{"type": "fence", "period": 8, "motion": {"velocity": [1, 0]}}]})";
  ASSERT_EQ(run_cli("render '" + scene + "' --out '" + dir + "/in/f.####.exr' --filter comb --quiet").status, 0);
  const std::string args = "resample --in '" + dir + "/in/f.####.exr' --in-rate 4 --out-rate 1 --filter box";
  const std::string fresh = dir + "/fresh/r.####.exr", out = dir + "/out/r.####.exr";
  ASSERT_EQ(run_cli(args + " --out '" + fresh + "' --quiet").status, 0);
  ASSERT_EQ(run_cli(args + " --out '" + out + "' --quiet").status, 0);
  ASSERT_TRUE(fs::exists(frame_path(out, 5)));
  const Damage d{0, 2, 3, 4};
  const std::vector<float> marked = damage(out, read_image(frame_path(fresh, 0)), d);
  const auto r = run_cli(args + " --out '" + out + "' --skip-existing");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("--skip-existing: 3 output frame(s) already present, 3 to make"), std::string::npos) << r.err;
  expect_resumed(out, fresh, 0, 5, d, marked);
  const auto again = run_cli(args + " --out '" + out + "' --skip-existing");
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_NE(again.out.find("nothing to do"), std::string::npos) << again.out;
}

}  // namespace
}  // namespace accumcl
