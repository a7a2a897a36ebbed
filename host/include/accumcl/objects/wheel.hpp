// wheel: a rim of `rim_width` inside `radius`, a hub of `hub_radius` and
// `spokes` spokes of `spoke_width` from the centre, spoke k along the
// object's angle + k/spokes turns.
#pragma once

#include "accumcl/objects/object.hpp"

namespace accumcl {

struct Wheel {
  static constexpr const char* kName = "wheel";
  static constexpr int kTypeId = OBJ_wheel;
  static constexpr std::array<const char*, 10> kKeys = {
      "type", "center", "radius", "spokes", "spoke_width", "rim_width", "hub_radius",
      "color", "angle", "motion"};
  double radius = 0;
  int spokes = 0;
  double spoke_width = 0;  // default radius/16
  double rim_width = 0;    // default radius/12
  double hub_radius = 0;   // default spoke_width

  static Wheel parse(const ObjectFields& f, Vec2& position);
  bool coloured(const std::array<float, 3>& color) const;
  void append_data(RecordData&) const {}
  void pack(const ObjectPose& pose, RecordOffsets& offsets, ObjectRecord& r) const;
  Coverage cover(double dx, double dy, double angle) const;
  void pack_exact(ExactObject& r, ExactScene& scene) const;
  Box bounds() const;
};

}  // namespace accumcl
