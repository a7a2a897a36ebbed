// "auto": --samples auto[:TOL], passes per tile until the tolerance
// (accumcl/adaptive.hpp). A speed mode over tiles of one nested schedule:
// the options that emulate hardware, fix one schedule for every pixel or
// give no nested points have no meaning in it.
#include "accumcl/adaptive.hpp"
#include "accumcl/error.hpp"
#include "accumcl/exact.hpp"
#include "accumcl/integrator_kind.hpp"
#include "accumcl/render_options.hpp"

#include "pass_rows.hpp"

#include <algorithm>

namespace accumcl {

namespace {

bool exact_applies(const RenderOptions& o, const Device& device, const Scene& scene) {
  return o.auto_samples->exact && !o.schedule.joint && device.info().fp64 && !scene.is_3d();
}

class AutoKind final : public IntegratorKind {
 public:
  std::string name() const override { return "auto"; }
  bool has_passes() const override { return true; }
  // A speed mode with its own defaults: nested Sobol' points, equal
  // weights, fp64 sums of an fp32 colour buffer (docs/render.md).
  void defaults(RenderOptions& o, const std::function<bool(const std::string&)>& given) const override {
    if (!given("--points")) o.schedule.points = PointSet::Sobol;
    if (!given("--weighting")) o.schedule.weighting = Weighting::Importance;
    if (!given("--accum")) o.accum.accum = AccumFormat::Fp64;
    // --integrate passes, said with --samples auto: every tile by passes.
    if (given("--integrate") && o.integrate == Integrate::Passes) o.auto_samples->exact = false;
  }
  // The schedule holds the most passes a tile may take.
  void resolve(RenderOptions& o) const override {
    o.schedule.samples = o.filter->is_comb() ? 1 : o.auto_samples->max_samples;
  }
  void check(const RenderOptions& o, const AccumConfig& c) const override {
    if (o.integrate != Integrate::Passes)
      throw InputError("--integrate " + o.integrate.name +
                       " has no passes for --samples auto to choose: leave out one of them");
    check_max_samples(o.auto_samples->max_samples);
    if (o.hardware.kind == Hardware::Kind::TBuffer)
      throw InputError("--samples auto is a speed mode, not a hardware emulation: leave out --hardware " +
                       to_string(o.hardware) + " (the T-buffer takes exactly M equal passes)");
    if (o.fused)
      throw InputError("--samples auto draws tiles in rounds of passes and has no fused kernel: leave out --fused");
    if (!o.cull) throw InputError("--samples auto works per tile: leave out --full");
    if (c.accum != AccumFormat::Fp64 || c.color != ColorFormat::Fp32)
      throw InputError("--samples auto accumulates in fp64 from an fp32 colour buffer (a speed mode, not an "
                       "emulated format): leave out --accum and --color");
    if (o.schedule.points != PointSet::Sobol)
      throw InputError("--samples auto refines a nested point set: --points sobol (its default), not --points " +
                       to_string(o.schedule.points));
    if (o.schedule.normalize != Normalize::Sum)
      throw InputError("--samples auto normalises each tile by its own passes' weights: leave out --normalize " +
                       to_string(o.schedule.normalize));
  }
  // The passes' buffers, and exact integration's lists (at most every
  // pixel: its coordinates, values in double and two event counts).
  std::vector<std::uint64_t> row_bytes(const RenderOptions& o, const AccumConfig& c) const override {
    std::vector<std::uint64_t> rows = pass_row_bytes(o, c);
    const std::uint64_t w = static_cast<std::uint64_t>(c.width);
    rows.insert(rows.end(), {w * 8, w * c.channels * sizeof(double), w * 4, w * 4});
    return rows;
  }
  void check_bands(const AccumConfig& c, int rows) const override {
    if (rows < c.height)
      throw InputError("--samples auto keeps the whole frame on the device, and scene " + std::to_string(c.width) +
                       "x" + std::to_string(c.height) + " would need bands of " + std::to_string(rows) +
                       " rows here: use --samples N");
  }
  void check_split(const RenderOptions&, const AccumConfig&) const override {
    throw InputError("--samples auto refines each tile in rounds on one device, it keeps no schedule to "
                     "split: use --split frames");
  }
  std::unique_ptr<Integrator> create(const IntegratorSetup& s) const override {
    auto rasterizer = make_pass_renderer(s.device, s.scene, s.band, s.options.rolling_shutter);
    rasterizer->set_pattern(s.pattern);
    // Exact integration for the tiles that choose it, where it applies: a
    // 2D scene (meshes have none yet) on a device with double precision,
    // and a spatial pattern it integrates too (--joint's passes each carry
    // their own offset instead).
    std::unique_ptr<ExactIntegrator> exact;
    if (exact_applies(s.options, s.device, s.scene))
      exact = std::make_unique<ExactIntegrator>(s.device, s.scene, s.options.filter, s.pattern,
                                                s.options.schedule.shutter_offset, s.band.channels,
                                                s.options.rolling_shutter, /*rows: its frame buffers unused*/ 1);
    return std::make_unique<AdaptiveIntegrator>(std::move(rasterizer), std::make_unique<AccumBuffer>(s.device, s.band),
                                                s.schedule, *s.options.auto_samples, std::move(exact));
  }
  std::vector<std::string> side_images() const override { return {"passes", "choice"}; }
  SummaryParts summary(const RenderStats& st, const RenderOptions& o, const AccumConfig& c,
                       std::size_t spp) const override {
    const TilePassStats& t = st.tiles;
    const long long max_samples = o.auto_samples->max_samples;
    const double frames = double(std::max<std::int64_t>(st.frames, 1));
    SummaryParts p;
    const double all = double(std::max<std::int64_t>(t.exact_tiles + t.pass_tiles + t.still_tiles, 1));
    p.inside = printf_text("--samples auto:%.3g, of %lld tiles per frame %.1f%% exact (%.1f events per sample), "
                           "%.1f%% passes (%lld min, %.1f mean, %lld max), %.1f%% still",
                           o.auto_samples->tolerance, static_cast<long long>(t.tiles),
                           100.0 * double(t.exact_tiles) / all, st.mean_events(),
                           100.0 * double(t.pass_tiles) / all, static_cast<long long>(t.min), t.mean,
                           static_cast<long long>(t.max), 100.0 * double(t.still_tiles) / all);
    p.rates = printf_text("rasterized %.3g samples per frame (%.3g%% of --samples %lld)",
                          double(st.pixel_passes) * double(spp) / frames,
                          100.0 * double(st.pixel_passes) /
                              std::max(double(c.width) * c.height * double(max_samples) * double(st.frames), 1.0),
                          max_samples);
    if (t.passes_only > 0 && o.auto_samples->exact)
      p.notes.push_back(o.schedule.joint
                            ? "--samples auto: with --joint each pass has its own spatial offset, which exact "
                              "integration does not take: every moving tile refined by passes"
                            : "--samples auto: exact integration does not apply here (a 3D scene, or a device "
                              "without double precision): every moving tile refined by passes");
    if (t.capped_tiles > 0) {
      const double tiles = double(t.tiles) * frames;
      const double pixels = double(c.width) * c.height * frames;
      p.notes.push_back(printf_text(
          "--max-samples %lld binds in %lld of %lld frame%s: %lld tile%s (%.3g%% of the tiles, %lld pixels, "
          "%.3g%% of the pixels) stopped with an estimated error above %.3g, within x %lld-%lld, y %lld-%lld "
          "(--verbose: the passes per tile beside each frame)",
          max_samples, static_cast<long long>(t.capped_frames), static_cast<long long>(st.frames),
          plural(st.frames), static_cast<long long>(t.capped_tiles), plural(t.capped_tiles),
          100.0 * double(t.capped_tiles) / tiles, static_cast<long long>(t.capped_pixels),
          100.0 * double(t.capped_pixels) / pixels, o.auto_samples->tolerance, static_cast<long long>(t.capped.x0),
          static_cast<long long>(t.capped.x1 - 1), static_cast<long long>(t.capped.y0),
          static_cast<long long>(t.capped.y1 - 1)));
    }
    return p;
  }
};

}  // namespace

const IntegratorKind& auto_kind() {
  static const AutoKind kind;
  return kind;
}

}  // namespace accumcl
