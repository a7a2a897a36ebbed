// `accumcl render` and `accumcl study` on a 3D scene file: the triangle
// pipeline behind the command's paths (the summary's triangle line; bands
// from ACCUMCL_MAX_ALLOC_BYTES, --full, --fused and --rolling-shutter giving
// the frames they promise), and the refusal of --integrate exact.
#include "accumcl/image_io.hpp"
#include "cli_runner.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

namespace accumcl {
namespace {

using testing::run_cli;
using testing::temp_dir;

// A lit quad turning about y behind a small unlit triangle moving right.
const char* kScene = R"({ "width": 40, "height": 32, "frames": [0, 1], "background": [0, 0, 0.2],
  "camera": { "type": "perspective", "yfov": 45, "near": 1, "far": 15,
              "position": [0, 0, 0], "target": [0, 0, -5], "up": [0, 1, 0] },
  "lights": [ { "position": [0, 3, 3, 0], "diffuse": [1, 1, 1], "specular": [1, 1, 1] } ],
  "objects": [
    { "type": "mesh", "positions": [[-1, -1, -4], [1, -1, -4], [1, 1, -4], [-1, 1, -4]],
      "indices": [[0, 1, 2], [0, 2, 3]], "material": { "diffuse": [0.8, 0.2, 0.2] },
      "motion": { "angular_velocity": 0.05, "axis": [0, 1, 0] } },
    { "type": "mesh", "positions": [[0, 0, -3], [1, 0, -3], [0, 1, -3]], "indices": [[0, 1, 2]],
      "color": [0, 1, 0], "motion": { "velocity": [0.2, 0, 0] } } ] })";

std::string scene_file(const std::string& dir) {
  const std::string p = dir + "/mesh.json";
  std::ofstream(p) << kScene;
  return p;
}

bool same_pixels(const std::string& a, const std::string& b) {
  const Image x = read_image(a), y = read_image(b);
  return x.width == y.width && x.height == y.height && x.channels == y.channels &&
         std::memcmp(x.pixels.data(), y.pixels.data(), x.pixels.size() * sizeof(float)) == 0;
}

TEST(MeshRenderCli, ExactIntegrationIsRefusedWithOneLine) {
  const std::string dir = temp_dir("mesh_cli_exact");
  const auto r = run_cli("render '" + scene_file(dir) + "' --out '" + dir + "/e.####.exr' --integrate exact");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "accumcl: exact integration does not reach meshes yet; use --integrate passes\n");
  EXPECT_FALSE(std::filesystem::exists(dir + "/e.0000.exr"));
}

TEST(MeshRenderCli, EveryPathGivesItsFrame) {
  const std::string dir = temp_dir("mesh_cli_paths");
  const std::string scene = scene_file(dir);
  const std::string common = " --samples 8 --frames 1 --color unorm8 --accum snorm16";
  auto render = [&](const std::string& name, const std::string& args, const std::string& env = "") {
    const auto r = run_cli("render '" + scene + "' --out '" + dir + "/" + name + ".####.exr'" + common + " " + args,
                           env);
    EXPECT_EQ(r.status, 0) << name << ": " << r.err;
    return r;
  };
  for (const std::string rolling : {"", "--rolling-shutter 0.5"}) {
    const auto full = render("full", "--full " + rolling);
    EXPECT_NE(full.out.find("triangles: 24 drawn, 0 culled, 0 outside the view, 0 degenerate skipped"),
              std::string::npos)
        << full.out;
    render("culled", rolling);
    render("fused", "--fused " + rolling);
    // Buffers of a few rows: the frame in bands.
    const auto bands = render("bands", rolling, "env ACCUMCL_MAX_ALLOC_BYTES=1000");
    EXPECT_NE(bands.err.find("bands of 4 rows"), std::string::npos) << bands.err;
    for (const char* other : {"culled", "fused", "bands"})
      EXPECT_TRUE(same_pixels(dir + "/full.0001.exr", dir + "/" + other + ".0001.exr")) << other << " " << rolling;
  }
  // The T-buffer, fused and multi-pass.
  render("tb", "--hardware tbuffer:8");
  render("tbf", "--hardware tbuffer:8 --fused");
  EXPECT_TRUE(same_pixels(dir + "/tb.0001.exr", dir + "/tbf.0001.exr"));
}

TEST(MeshRenderCli, StudyUsesThePassRenderAsTheReference) {
  const std::string dir = temp_dir("mesh_cli_study");
  const auto r = run_cli("study '" + scene_file(dir) + "' --out '" + dir + "/st' --frames 0 --filters box "
                         "--weightings weighted --points sobol --samples 2,4 --hardware accum --seeds 1 --repeats 1");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE((r.out + r.err).find("exact integration refused (exact integration does not reach meshes yet"),
            std::string::npos)
      << r.err;
  const std::string csv = testing::slurp(dir + "/st/results.csv");
  EXPECT_NE(csv.find("\"sobol:N="), std::string::npos) << csv;
}

}  // namespace
}  // namespace accumcl
