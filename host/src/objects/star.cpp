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

void Star::pack_exact(ExactObject& r, ExactScene&) const {
  r.param[0] = radius;
  r.spokes = spokes;
}

Box Star::bounds() const { return {-radius, -radius, radius, radius}; }

}  // namespace accumcl
