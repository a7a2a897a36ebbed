#include "accumcl/reference_renderer.hpp"

#include <cmath>
#include <numbers>

namespace accumcl {
namespace {

double frac(double v) { return v - std::floor(v); }

bool inside_polygon(const std::vector<Vec2>& pts, double x, double y) {
  bool inside = false;
  for (std::size_t i = 0, j = pts.size() - 1; i < pts.size(); j = i++) {
    const Vec2& a = pts[j];
    const Vec2& b = pts[i];
    if ((b.y > y) != (a.y > y) && x < b.x + (y - b.y) * (a.x - b.x) / (a.y - b.y))
      inside = !inside;
  }
  return inside;
}

}  // namespace

std::array<double, 3> reference_shade(const Scene& scene, double x, double y, double time) {
  std::array<double, 3> c{scene.background[0], scene.background[1], scene.background[2]};
  constexpr double two_pi = 2.0 * std::numbers::pi;
  for (const SceneObject& o : scene.objects) {
    const Vec2 p = o.position_at(time);
    const double a = o.angle_at(time);
    const double dx = x - p.x, dy = y - p.y;
    const std::array<double, 3> oc{o.color[0], o.color[1], o.color[2]};
    switch (o.type) {
      case ObjectType::Fence: {
        const double s = dx * std::cos(two_pi * a) + dy * std::sin(two_pi * a);
        if (frac(s / o.period) < o.duty) c = oc;
        break;
      }
      case ObjectType::Star: {
        const double r = std::hypot(dx, dy);
        if (r <= o.radius && frac((std::atan2(dy, dx) / two_pi - a) * o.spokes) < 0.5) c = oc;
        break;
      }
      case ObjectType::Wheel: {
        const double r = std::hypot(dx, dy);
        if (r > o.radius) break;
        bool in = r >= o.radius - o.rim_width || r <= o.hub_radius;
        for (int k = 0; k < o.spokes && !in; ++k) {
          // Spoke k points along angle a + k/spokes.
          const double phi = two_pi * (a + double(k) / o.spokes);
          const double along = dx * std::cos(phi) + dy * std::sin(phi);
          const double across = -dx * std::sin(phi) + dy * std::cos(phi);
          in = along >= 0 && std::fabs(across) <= 0.5 * o.spoke_width;
        }
        if (in) c = oc;
        break;
      }
      case ObjectType::Polygon: {
        const double ca = std::cos(two_pi * a), sa = std::sin(two_pi * a);
        if (inside_polygon(o.points, dx * ca + dy * sa, dy * ca - dx * sa)) c = oc;
        break;
      }
      case ObjectType::Image: {
        const double ca = std::cos(two_pi * a), sa = std::sin(two_pi * a);
        const double lx = dx * ca + dy * sa + 0.5 * o.image.width;
        const double ly = dy * ca - dx * sa + 0.5 * o.image.height;
        if (lx < 0 || ly < 0 || lx >= o.image.width || ly >= o.image.height) break;
        const int tx = std::min(int(lx), o.image.width - 1);
        const int ty = std::min(int(ly), o.image.height - 1);
        const int ch = o.image.channels;
        std::array<double, 3> t;
        double alpha = 1.0;
        if (ch <= 2) {
          t.fill(o.image.at(tx, ty, 0));
          if (ch == 2) alpha = o.image.at(tx, ty, 1);
        } else {
          for (int k = 0; k < 3; ++k) t[k] = o.image.at(tx, ty, k);
          if (ch == 4) alpha = o.image.at(tx, ty, 3);
        }
        for (int k = 0; k < 3; ++k) c[k] = c[k] * (1.0 - alpha) + t[k] * alpha;
        break;
      }
    }
  }
  return c;
}

std::vector<double> reference_pass(const Scene& scene, const std::vector<SpatialSample>& pattern,
                                   double time, double dx, double dy, int channels) {
  std::vector<double> out(static_cast<std::size_t>(scene.width) * scene.height * channels, 0.0);
  for (int j = 0; j < scene.height; ++j)
    for (int i = 0; i < scene.width; ++i) {
      double* px = out.data() + (static_cast<std::size_t>(j) * scene.width + i) * channels;
      for (const SpatialSample& s : pattern) {
        const std::array<double, 3> c =
            reference_shade(scene, i + 0.5 + dx + s.dx, j + 0.5 + dy + s.dy, time);
        for (int k = 0; k < channels; ++k) px[k] += s.weight * (k < 3 ? c[k] : 1.0);
      }
    }
  return out;
}

std::vector<double> reference_render_ideal(const Scene& scene, const Schedule& schedule,
                                           const std::vector<SpatialSample>& pattern,
                                           std::int64_t frame, int channels) {
  std::vector<double> acc(static_cast<std::size_t>(scene.width) * scene.height * channels, 0.0);
  for (const Pass& p : schedule.passes) {
    const std::vector<double> c =
        reference_pass(scene, pattern, static_cast<double>(frame) + p.t, p.dx, p.dy, channels);
    for (std::size_t i = 0; i < acc.size(); ++i) acc[i] += p.weight * c[i];
  }
  return acc;
}

Image reference_render(const Scene& scene, const Schedule& schedule,
                       const std::vector<SpatialSample>& pattern, std::int64_t frame,
                       const AccumConfig& config) {
  ReferenceAccumBuffer acc(config);
  acc.clear(0.0f);
  for (const Pass& p : schedule.passes) {
    const std::vector<double> c = reference_pass(scene, pattern, static_cast<double>(frame) + p.t,
                                                 p.dx, p.dy, config.channels);
    Image img(scene.width, scene.height, config.channels);
    for (std::size_t i = 0; i < c.size(); ++i) img.pixels[i] = static_cast<float>(c[i]);
    acc.upload_color(img);
    acc.accum(static_cast<float>(p.weight));
  }
  acc.ret(1.0f);
  return acc.download_color();
}

}  // namespace accumcl
