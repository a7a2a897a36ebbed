// "passes": the emulated hardware. The frame's schedule, each pass
// rasterized into the colour buffer and accumulated into the accumulation
// buffer or the T-buffer (--hardware), or all of them in one kernel
// (--fused); accumcl/integrator.hpp.
#include "accumcl/error.hpp"
#include "accumcl/integrator_kind.hpp"
#include "accumcl/render_options.hpp"

#include "pass_rows.hpp"

#include <algorithm>

namespace accumcl {

std::vector<std::uint64_t> pass_row_bytes(const RenderOptions& o, const AccumConfig& c) {
  const std::uint64_t row = static_cast<std::uint64_t>(c.width) * c.channels;
  const bool tbuffer = o.hardware.kind == Hardware::Kind::TBuffer;
  return {row * (c.color == ColorFormat::Unorm8 ? 1 : 4),
          tbuffer ? row * static_cast<std::uint64_t>(o.hardware.buffers) : row * accum_bytes_per_element(c.accum)};
}

namespace {

class PassesKind final : public IntegratorKind {
 public:
  std::string name() const override { return "passes"; }
  bool has_passes() const override { return true; }
  void check(const RenderOptions&, const AccumConfig&) const override {}
  std::vector<std::uint64_t> row_bytes(const RenderOptions& o, const AccumConfig& c) const override {
    return pass_row_bytes(o, c);
  }
  void check_split(const RenderOptions& o, const AccumConfig& c) const override {
    if (o.hardware.kind == Hardware::Kind::TBuffer)
      throw InputError("--hardware " + to_string(o.hardware) +
                       " averages its M sub-buffers at scan-out, it keeps no sum to split: use "
                       "--hardware accum or --split frames");
    check_accum_split(c);
  }
  std::unique_ptr<Integrator> create(const IntegratorSetup& s) const override {
    const RenderOptions& o = s.options;
    auto rasterizer = make_pass_renderer(s.device, s.scene, s.band, o.rolling_shutter);
    rasterizer->set_pattern(s.pattern);
    if (o.hardware.kind == Hardware::Kind::TBuffer)
      return std::make_unique<PassIntegrator>(std::move(rasterizer),
                                              std::make_unique<TBuffer>(s.device, s.band, o.hardware.buffers),
                                              s.schedule, o.fused, o.cull);
    return std::make_unique<PassIntegrator>(std::move(rasterizer), std::make_unique<AccumBuffer>(s.device, s.band),
                                            s.schedule, o.fused, o.cull);
  }
  // Rates count every pixel of every pass (what the frames amount to); the
  // share rasterized is what culling left to draw.
  SummaryParts summary(const RenderStats& st, const RenderOptions&, const AccumConfig& c,
                       std::size_t spp) const override {
    const double sec = std::max(st.seconds, 1e-9);
    const double pixel_passes = double(c.width) * c.height * double(st.passes);
    SummaryParts p;
    p.inside = printf_text("%lld passes", static_cast<long long>(st.passes));
    p.rates = printf_text("%.3g pixel-passes/s, %.3g samples/s; rasterized %.3g samples per frame (%.3g%% of all)",
                          pixel_passes / sec, pixel_passes * double(spp) / sec,
                          double(st.pixel_passes) * double(spp) / double(std::max<std::int64_t>(st.frames, 1)),
                          100.0 * double(st.pixel_passes) / std::max(pixel_passes, 1.0));
    return p;
  }
};

}  // namespace

const IntegratorKind& passes_kind() {
  static const PassesKind kind;
  return kind;
}

}  // namespace accumcl
