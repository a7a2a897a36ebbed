#include "accumcl/reference_renderer.hpp"

#include <variant>

namespace accumcl {
namespace {
Rect region_or_frame(const Scene& scene, const std::optional<Rect>& region) {
  return region.value_or(Rect{0, 0, scene.width, scene.height});
}
}  // namespace

std::array<double, 3> reference_shade(const Scene& scene, double x, double y, double time) {
  std::array<double, 3> c{scene.background[0], scene.background[1], scene.background[2]};
  for (const SceneObject& o : scene.objects) {
    const Vec2 p = o.position_at(time);
    const Coverage cov = std::visit(
        [&](const auto& shape) { return shape.cover(x - p.x, y - p.y, o.angle_at(time)); }, o.shape);
    if (!cov.covers) continue;
    if (cov.flat)
      c = {o.color[0], o.color[1], o.color[2]};
    else
      for (int k = 0; k < 3; ++k) c[k] = c[k] * (1.0 - cov.alpha) + cov.rgb[k] * cov.alpha;
  }
  return c;
}

std::vector<double> reference_pass(const Scene& scene, const std::vector<SpatialSample>& pattern,
                                   double time, double dx, double dy, int channels,
                                   std::optional<Rect> region, double rolling_shutter) {
  const Rect r = region_or_frame(scene, region);
  std::vector<double> out(static_cast<std::size_t>(r.width) * r.height * channels, 0.0);
  for (int j = r.y; j < r.y + r.height; ++j) {
    const double t = time + rolling_shutter_shift(rolling_shutter, j, scene.height);
    for (int i = r.x; i < r.x + r.width; ++i) {
      double* px =
          out.data() + (static_cast<std::size_t>(j - r.y) * r.width + (i - r.x)) * channels;
      for (const SpatialSample& s : pattern) {
        const std::array<double, 3> c =
            reference_shade(scene, i + 0.5 + dx + s.dx, j + 0.5 + dy + s.dy, t);
        for (int k = 0; k < channels; ++k) px[k] += s.weight * (k < 3 ? c[k] : 1.0);
      }
    }
  }
  return out;
}

std::vector<double> reference_render_ideal(const Scene& scene, const Schedule& schedule,
                                           const std::vector<SpatialSample>& pattern,
                                           std::int64_t frame, int channels,
                                           std::optional<Rect> region, double rolling_shutter) {
  const Rect r = region_or_frame(scene, region);
  std::vector<double> acc(static_cast<std::size_t>(r.width) * r.height * channels, 0.0);
  for (const Pass& p : schedule.passes) {
    const std::vector<double> c = reference_pass(scene, pattern, static_cast<double>(frame) + p.t,
                                                 p.dx, p.dy, channels, r, rolling_shutter);
    for (std::size_t i = 0; i < acc.size(); ++i) acc[i] += p.weight * c[i];
  }
  return acc;
}

Image reference_render(const Scene& scene, const Schedule& schedule,
                       const std::vector<SpatialSample>& pattern, std::int64_t frame,
                       const AccumConfig& config, std::optional<Rect> region,
                       double rolling_shutter) {
  const Rect r = region_or_frame(scene, region);
  AccumConfig c_r = config;
  c_r.width = r.width;
  c_r.height = r.height;
  ReferenceAccumBuffer acc(c_r);
  acc.clear(0.0f);
  for (const Pass& p : schedule.passes) {
    const std::vector<double> c = reference_pass(scene, pattern, static_cast<double>(frame) + p.t,
                                                 p.dx, p.dy, config.channels, r, rolling_shutter);
    Image img(r.width, r.height, config.channels);
    for (std::size_t i = 0; i < c.size(); ++i) img.pixels[i] = static_cast<float>(c[i]);
    acc.upload_color(img);
    acc.accum(static_cast<float>(p.weight));
  }
  acc.ret(1.0f);
  return acc.download_color();
}

}  // namespace accumcl
