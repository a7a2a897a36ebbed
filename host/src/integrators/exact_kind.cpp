// "exact": the N = infinity limit, per spatial sample in double precision
// (accumcl/exact.hpp). It has no schedule and no buffer formats.
#include "accumcl/error.hpp"
#include "accumcl/exact.hpp"
#include "accumcl/integrator_kind.hpp"
#include "accumcl/render_options.hpp"

#include <algorithm>

namespace accumcl {
namespace {

class ExactKind final : public IntegratorKind {
 public:
  std::string name() const override { return "exact"; }
  bool has_passes() const override { return false; }
  std::vector<std::string> ignored_options() const override {
    return {"--samples", "--weighting", "--points", "--seed", "--normalize",
            "--scramble", "--joint", "--accum", "--color", "--overflow"};
  }
  std::string ignored_because() const override {
    return "computes the N = infinity limit in double precision";
  }
  void check(const RenderOptions& o, const AccumConfig&) const override {
    if (o.hardware.kind == Hardware::Kind::TBuffer)
      throw InputError("--integrate exact integrates exactly and emulates no hardware: leave out "
                       "--hardware " + to_string(o.hardware) + " (or use --integrate passes)");
    if (o.fused) throw InputError("--integrate exact has no passes to fuse: leave out --fused");
  }
  void check_scene(const Scene& scene, const RenderOptions&) const override {
    if (scene.is_3d())
      throw InputError("exact integration does not reach meshes yet; use --integrate passes");
  }
  // The frame in double, two event counts per pixel.
  std::vector<std::uint64_t> row_bytes(const RenderOptions&, const AccumConfig& c) const override {
    const std::uint64_t w = static_cast<std::uint64_t>(c.width);
    return {w * c.channels * sizeof(double), w * 4, w * 4};
  }
  std::unique_ptr<Integrator> create(const IntegratorSetup& s) const override {
    const RenderOptions& o = s.options;
    return std::make_unique<ExactIntegrator>(s.device, s.scene, o.filter, s.pattern, o.schedule.shutter_offset,
                                             s.band.channels, o.rolling_shutter, s.band.height);
  }
  SummaryParts summary(const RenderStats& st, const RenderOptions&, const AccumConfig& c,
                       std::size_t spp) const override {
    SummaryParts p;
    p.inside = printf_text("exact, %.1f events per sample on average, %lld at most", st.mean_events(),
                           static_cast<long long>(st.max_events));
    p.rates = printf_text("%.3g samples/s", double(c.width) * c.height * double(spp) * double(st.frames) /
                                                std::max(st.seconds, 1e-9));
    return p;
  }
};

}  // namespace

const IntegratorKind& exact_kind() {
  static const ExactKind kind;
  return kind;
}

}  // namespace accumcl
