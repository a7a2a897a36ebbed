#include "accumcl/objects/fence.hpp"

#include "object_math.hpp"

#include <cmath>
#include <cstdio>

namespace accumcl {
using namespace objects;

Fence Fence::parse(const ObjectFields& f, Vec2& position) {
  Fence o;
  o.period = f.positive("period");
  if (f.has("duty")) {
    o.duty = f.number("duty");
    if (o.duty < 0 || o.duty > 1) f.fail("duty", "expected a number in [0, 1], got " + f.text("duty"));
  }
  if (f.has("position")) position = f.vec2("position");
  return o;
}

double Fence::min_period(int width, int height) {
  return std::ldexp(1.0, std::ilogb(double(width) + double(height)) - 23 + 8);
}

SceneCheck Fence::check_in_scene(int width, int height) const {
  const double min = min_period(width, height);
  if (period >= min) return {};
  char what[200];
  std::snprintf(what, sizeof what,
                "a period of %.3g px is finer than the renderer resolves in a %dx%d scene "
                "(at least %.3g px; its slat test runs in fp32)",
                period, width, height, min);
  return {"period", what};
}

bool Fence::coloured(const std::array<float, 3>& color) const { return !grey(color); }

void Fence::pack(const ObjectPose& pose, RecordOffsets&, ObjectRecord& r) const {
  const double ca = std::cos(kTwoPi * pose.angle), sa = std::sin(kTwoPi * pose.angle);
  FenceRecord& f = r.u.fence;
  f.cos_a = static_cast<float>(ca);
  f.sin_a = static_cast<float>(sa);
  double phase = std::fmod(pose.position.x * ca + pose.position.y * sa, period);
  if (phase < 0) phase += period;
  f.phase = static_cast<float>(phase);
  f.period = static_cast<float>(period);
  f.slat_width = static_cast<float>(duty * period);
  f.inv_period = static_cast<float>(1.0 / period);
}

Coverage Fence::cover(double dx, double dy, double angle) const {
  const double s = dx * std::cos(kTwoPi * angle) + dy * std::sin(kTwoPi * angle);
  return {frac(s / period) < duty};
}

void Fence::pack_exact(ExactObject& r, ExactScene&) const {
  r.param[0] = period;
  r.param[1] = duty;
  r.param[2] = 1.0 / period;
}

// Slats repeat across the whole plane.
Box Fence::bounds() const { return {0, 0, 0, 0, true}; }

}  // namespace accumcl
