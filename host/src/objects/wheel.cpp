#include "accumcl/objects/wheel.hpp"

#include "accumcl/objects/star.hpp"
#include "object_math.hpp"

namespace accumcl {
using namespace objects;

Wheel Wheel::parse(const ObjectFields& f, Vec2& position) {
  Wheel o;
  position = f.vec2("center");
  o.radius = f.positive("radius");
  o.spokes = parse_spokes(f);
  o.spoke_width = f.has("spoke_width") ? f.positive("spoke_width") : o.radius / 16.0;
  o.rim_width = f.has("rim_width") ? f.non_negative("rim_width") : o.radius / 12.0;
  o.hub_radius = f.has("hub_radius") ? f.non_negative("hub_radius") : o.spoke_width;
  if (o.rim_width > o.radius) f.fail("rim_width", "expected at most the radius");
  return o;
}

bool Wheel::coloured(const std::array<float, 3>& color) const { return !grey(color); }

void Wheel::pack(const ObjectPose& pose, RecordOffsets&, ObjectRecord& r) const {
  WheelRecord& w = r.u.wheel;
  w.cx = static_cast<float>(pose.position.x);
  w.cy = static_cast<float>(pose.position.y);
  w.angle = static_cast<float>(frac(pose.angle));
  w.radius = static_cast<float>(radius);
  w.spokes = static_cast<float>(spokes);
  w.half_spoke = static_cast<float>(0.5 * spoke_width);
  w.rim_inner = static_cast<float>(radius - rim_width);
  w.hub_radius = static_cast<float>(hub_radius);
}

Coverage Wheel::cover(double dx, double dy, double angle) const {
  const double r = std::hypot(dx, dy);
  if (r > radius) return {};
  bool in = r >= radius - rim_width || r <= hub_radius;
  for (int k = 0; k < spokes && !in; ++k) {
    // Spoke k points along angle + k/spokes.
    const double phi = kTwoPi * (angle + double(k) / spokes);
    const double along = dx * std::cos(phi) + dy * std::sin(phi);
    const double across = -dx * std::sin(phi) + dy * std::cos(phi);
    in = along >= 0 && std::fabs(across) <= 0.5 * spoke_width;
  }
  return {in};
}

// The spokes' directions in the wheel's own frame, (cos, sin) of 2 pi k /
// spokes, for kernels/exact/wheel.h.
void Wheel::pack_exact(ExactObject& r, ExactScene& scene) const {
  r.param[0] = radius;
  r.reach = radius;  // a disc, not its bounding box
  r.param[1] = 0.5 * spoke_width;
  r.param[2] = radius - rim_width;
  r.param[3] = hub_radius;
  r.spokes = spokes;
  r.first = static_cast<int>(scene.points.size() / 2);
  for (int k = 0; k < spokes; ++k) {
    scene.points.push_back(std::cos(2.0 * M_PI * k / spokes));
    scene.points.push_back(std::sin(2.0 * M_PI * k / spokes));
  }
}

Box Wheel::bounds() const { return {-radius, -radius, radius, radius}; }

}  // namespace accumcl
