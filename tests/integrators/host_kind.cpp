// A test-only integrator kind, "host": each frame's schedule summed in
// double on the host by the C++ reference renderer (no kernels). Linked into
// a copy of the command (accumcl_host_kind, tests/CMakeLists.txt) beside
// the command's own sources, it shows that a kind registered with
// register_integrator_kind is reachable from `render --integrate host`
// without an edit anywhere else.
#include "accumcl/error.hpp"
#include "accumcl/integrator_kind.hpp"
#include "accumcl/reference_renderer.hpp"
#include "accumcl/renderer.hpp"

#include <algorithm>

namespace accumcl {
namespace {

class HostIntegrator final : public Integrator {
 public:
  explicit HostIntegrator(const IntegratorSetup& s)
      : scene_(s.scene), pattern_(s.pattern), schedule_(s.schedule), channels_(s.band.channels),
        region_{0, 0, s.band.width, s.band.height} {}

  void enqueue(std::int64_t frame) override {
    const Schedule sched = schedule_(frame);
    const std::vector<double> v = reference_render_ideal(scene_, sched, pattern_, frame, channels_, region_);
    image_ = Image(region_.width, region_.height, channels_);
    std::transform(v.begin(), v.end(), image_.pixels.begin(), [](double x) { return static_cast<float>(x); });
    stats_ = {};
    stats_.frames = 1;
    stats_.passes = static_cast<std::int64_t>(sched.passes.size());
  }
  Image download() const override { return image_; }
  RenderStats last_stats() const override { return stats_; }
  void set_region(const Rect& region) override { region_ = region; }

 private:
  const Scene& scene_;
  const std::vector<SpatialSample>& pattern_;
  std::function<Schedule(std::int64_t)> schedule_;
  int channels_;
  Rect region_;
  Image image_;
  RenderStats stats_;
};

class HostKind final : public IntegratorKind {
 public:
  std::string name() const override { return "host"; }
  bool has_passes() const override { return true; }
  void check(const RenderOptions& o, const AccumConfig&) const override {
    if (o.fused) throw InputError("--integrate host draws on the host: leave out --fused");
  }
  // No device buffers; the frame in double, as a nominal cost.
  std::vector<std::uint64_t> row_bytes(const RenderOptions&, const AccumConfig& c) const override {
    return {static_cast<std::uint64_t>(c.width) * c.channels * sizeof(double)};
  }
  std::unique_ptr<Integrator> create(const IntegratorSetup& s) const override {
    return std::make_unique<HostIntegrator>(s);
  }
  SummaryParts summary(const RenderStats& st, const RenderOptions&, const AccumConfig&,
                       std::size_t) const override {
    return {printf_text("host, %lld passes", static_cast<long long>(st.passes)), "in double on the host", {}};
  }
};

const bool registered = [] {
  register_integrator_kind(std::make_unique<HostKind>());
  return true;
}();

}  // namespace
}  // namespace accumcl
