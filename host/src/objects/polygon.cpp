#include "accumcl/objects/polygon.hpp"

#include "object_math.hpp"

#include <algorithm>

namespace accumcl {
using namespace objects;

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

Polygon Polygon::parse(const ObjectFields& f, Vec2& position) {
  const std::vector<Vec2> abs = f.points("points", 3);
  if (f.has("center")) {
    position = f.vec2("center");
  } else {
    position = {};
    for (const Vec2& p : abs) {
      position.x += p.x / double(abs.size());
      position.y += p.y / double(abs.size());
    }
  }
  Polygon o;
  for (const Vec2& p : abs) o.points.push_back({p.x - position.x, p.y - position.y});
  return o;
}

bool Polygon::coloured(const std::array<float, 3>& color) const { return !grey(color); }

void Polygon::append_data(RecordData& data) const {
  for (const Vec2& q : points) {
    data.points.push_back(static_cast<float>(q.x));
    data.points.push_back(static_cast<float>(q.y));
  }
}

void Polygon::pack(const ObjectPose& pose, RecordOffsets& offsets, ObjectRecord& r) const {
  PolygonRecord& p = r.u.polygon;
  p.cx = static_cast<float>(pose.position.x);
  p.cy = static_cast<float>(pose.position.y);
  p.cos_a = static_cast<float>(std::cos(kTwoPi * pose.angle));
  p.sin_a = static_cast<float>(std::sin(kTwoPi * pose.angle));
  p.first_point = offsets.point;
  p.num_points = static_cast<float>(points.size());
  double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
  for (const Vec2& q : points) {
    x0 = std::min(x0, q.x), y0 = std::min(y0, q.y);
    x1 = std::max(x1, q.x), y1 = std::max(y1, q.y);
  }
  p.min_x = std::nextafter(static_cast<float>(x0), -INFINITY);
  p.min_y = std::nextafter(static_cast<float>(y0), -INFINITY);
  p.max_x = std::nextafter(static_cast<float>(x1), INFINITY);
  p.max_y = std::nextafter(static_cast<float>(y1), INFINITY);
  offsets.point += static_cast<std::int32_t>(points.size());
}

Coverage Polygon::cover(double dx, double dy, double angle) const {
  const double ca = std::cos(kTwoPi * angle), sa = std::sin(kTwoPi * angle);
  return {inside_polygon(points, dx * ca + dy * sa, dy * ca - dx * sa)};
}

void Polygon::pack_exact(ExactObject& r, ExactScene& scene) const {
  r.first = static_cast<int>(scene.points.size() / 2);
  r.count = static_cast<int>(points.size());
  for (const Vec2& q : points) {
    scene.points.push_back(q.x);
    scene.points.push_back(q.y);
  }
}

Box Polygon::bounds() const {
  Box b{1e300, 1e300, -1e300, -1e300};
  for (const Vec2& q : points) {
    b.x0 = std::min(b.x0, q.x), b.y0 = std::min(b.y0, q.y);
    b.x1 = std::max(b.x1, q.x), b.y1 = std::max(b.y1, q.y);
  }
  return b;
}

}  // namespace accumcl
