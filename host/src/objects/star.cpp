#include "accumcl/objects/star.hpp"

#include "object_math.hpp"

namespace accumcl {
using namespace objects;

int parse_spokes(const ObjectFields& f) {
  const std::int64_t s = f.integer("spokes");
  if (s < 1) f.fail("spokes", "expected an integer >= 1, got " + f.text("spokes"));
  if (s > 100000) f.fail("spokes", "expected at most 100000 spokes, got " + f.text("spokes"));
  return static_cast<int>(s);
}

Star Star::parse(const ObjectFields& f, Vec2& position) {
  Star o;
  position = f.vec2("center");
  o.radius = f.positive("radius");
  o.spokes = parse_spokes(f);
  return o;
}

bool Star::coloured(const std::array<float, 3>& color) const { return !grey(color); }

void Star::pack(const ObjectPose& pose, RecordOffsets&, ObjectRecord& r) const {
  StarRecord& s = r.u.star;
  s.cx = static_cast<float>(pose.position.x);
  s.cy = static_cast<float>(pose.position.y);
  s.angle = static_cast<float>(frac(pose.angle));
  s.radius2 = static_cast<float>(radius * radius);
  s.spokes = static_cast<float>(spokes);
}

Coverage Star::cover(double dx, double dy, double angle) const {
  const double r = std::hypot(dx, dy);
  return {r <= radius && frac((std::atan2(dy, dx) / kTwoPi - angle) * spokes) < 0.5};
}

// The directions of the 2 spokes rays between sectors, at polar angles
// 2 pi angle + k pi / spokes, for star_edge_root (kernels/exact/star.h).
void Star::pack_exact(ExactObject& r, ExactScene& scene) const {
  r.param[0] = radius;
  r.reach = radius;  // a disc, not its bounding box
  r.spokes = spokes;
  r.first = static_cast<int>(scene.points.size() / 2);
  for (int k = 0; k < 2 * spokes; ++k) {
    const double phi = 2.0 * M_PI * r.angle + M_PI * k / spokes;
    scene.points.push_back(std::cos(phi));
    scene.points.push_back(std::sin(phi));
  }
}

Box Star::bounds() const { return {-radius, -radius, radius, radius}; }

}  // namespace accumcl
