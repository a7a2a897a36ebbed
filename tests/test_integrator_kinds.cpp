// The integrator registry (accumcl/integrator_kind.hpp): the built-in kinds,
// and a kind registered from outside the library (tests/integrators/
// host_kind.cpp, linked into accumcl_host_kind beside the command's own
// sources) reached from `render --integrate NAME` with no other edit.
#include "accumcl/error.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/integrator_kind.hpp"
#include "accumcl/renderer.hpp"
#include "cli_runner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <fstream>

using namespace accumcl;
using namespace accumcl::testing;

namespace {

CliResult run_host_kind(const std::string& args, const std::string& env = "") {
  const std::string dir = temp_dir("integrator_kinds_run");
  const std::string cmd = env + (env.empty() ? "" : " ") + "'" + ACCUMCL_HOST_KIND_CLI_PATH + "' " + args + " >'" +
                          dir + "/out' 2>'" + dir + "/err' </dev/null";
  const int raw = std::system(cmd.c_str());
  CliResult r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : 128 + WTERMSIG(raw);
  r.out = slurp(dir + "/out");
  r.err = slurp(dir + "/err");
  return r;
}

std::string write_scene(const std::string& dir) {
  const std::string path = dir + "/scene.json";
  std::ofstream(path) << R"({"width": 40, "height": 24, "background": [0.1, 0.1, 0.1], "objects": [
    {"type": "polygon", "points": [[4, 4], [20, 6], [10, 18]], "color": [1, 0.5, 0.25],
     "motion": {"velocity": [7, 1]}},
    {"type": "star", "center": [28, 12], "radius": 9, "spokes": 6, "color": [0.2, 0.9, 0.4],
     "motion": {"angular_velocity": 0.05}}]})";
  return path;
}

double max_difference(const Image& a, const Image& b) {
  EXPECT_EQ(a.pixels.size(), b.pixels.size());
  double d = 0;
  for (std::size_t i = 0; i < a.pixels.size() && i < b.pixels.size(); ++i)
    d = std::max(d, std::fabs(double(a.pixels[i]) - double(b.pixels[i])));
  return d;
}

}  // namespace

TEST(IntegratorKinds, BuiltInKindsAndTheirWords) {
  EXPECT_EQ(integrator_kind("passes").name(), "passes");
  EXPECT_EQ(integrator_kind("exact").name(), "exact");
  EXPECT_EQ(parse_integrate("exact"), Integrate::Exact);
  // --samples auto selects its kind; "auto" is not an --integrate word.
  EXPECT_THROW(integrator_kind("auto"), InputError);
  RenderOptions o;
  o.auto_samples = AutoSamples{};
  EXPECT_EQ(&integrator_kind_of(o), &auto_kind());
  o.auto_samples.reset();
  EXPECT_EQ(&integrator_kind_of(o), &passes_kind());
  try {
    integrator_kind("bogus");
    ADD_FAILURE() << "bogus was accepted";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "--integrate bogus: expected passes or exact");
  }
}

TEST(IntegratorKinds, ATakenNameIsRefused) {
  struct Copy final : IntegratorKind {
    std::string name() const override { return "exact"; }
    bool has_passes() const override { return false; }
    void check(const RenderOptions&, const AccumConfig&) const override {}
    std::vector<std::uint64_t> row_bytes(const RenderOptions&, const AccumConfig&) const override { return {1}; }
    std::unique_ptr<Integrator> create(const IntegratorSetup&) const override { return nullptr; }
    SummaryParts summary(const RenderStats&, const RenderOptions&, const AccumConfig&, std::size_t) const override {
      return {};
    }
  };
  EXPECT_THROW(register_integrator_kind(std::make_unique<Copy>()), std::invalid_argument);
}

TEST(IntegratorKinds, ARegisteredKindIsReachableFromRenderIntegrate) {
  const std::string dir = temp_dir("integrator_kinds");
  const std::string scene = write_scene(dir);
  const std::string common = "render '" + scene + "' --filter box --samples 8 --spatial-samples 4 --frames 2 ";
  // The command without the kind does not know it...
  const CliResult plain = run_cli(common + "--integrate host --out '" + dir + "/x.exr'");
  EXPECT_EQ(plain.status, 2) << plain.err;
  EXPECT_NE(plain.err.find("--integrate host: expected passes or exact"), std::string::npos) << plain.err;
  // ... the one linked with it lists it and renders with it.
  const CliResult bad = run_host_kind(common + "--integrate bogus --out '" + dir + "/x.exr'");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("expected passes or exact or host"), std::string::npos) << bad.err;
  const CliResult host = run_host_kind(common + "--integrate host --out '" + dir + "/host.exr'");
  ASSERT_EQ(host.status, 0) << host.err;
  EXPECT_NE(host.out.find("(40x24, host, 8 passes, 4 spatial samples per pixel)"), std::string::npos) << host.out;
  // Its check() is the kind's own.
  const CliResult fused = run_host_kind(common + "--integrate host --fused --out '" + dir + "/f.exr'");
  EXPECT_EQ(fused.status, 2);
  EXPECT_NE(fused.err.find("--integrate host draws on the host: leave out --fused"), std::string::npos) << fused.err;
  // The same passes summed in double on the host and in fp32 on the device.
  const CliResult dev = run_cli(common + "--out '" + dir + "/passes.exr'");
  ASSERT_EQ(dev.status, 0) << dev.err;
  const Image h = read_image(dir + "/host.exr"), p = read_image(dir + "/passes.exr");
  EXPECT_LT(max_difference(h, p), 1e-5);
  // Bands reach it too: the renderer splits the frame, the kind draws each band.
  const CliResult banded = run_host_kind(common + "--integrate host --out '" + dir + "/bands.exr'",
                                         "ACCUMCL_MAX_ALLOC_BYTES=" + std::to_string(40 * 3 * 8 * 5));
  ASSERT_EQ(banded.status, 0) << banded.err;
  EXPECT_NE(banded.err.find("bands of 5 rows"), std::string::npos) << banded.err;
  EXPECT_EQ(read_image(dir + "/bands.exr").pixels, h.pixels);
}
