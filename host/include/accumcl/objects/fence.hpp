// fence: vertical slats (turned by the object's angle) of width duty*period
// every `period` px, whose left edges sit at x = position.x (mod period).
#pragma once

#include "accumcl/objects/object.hpp"

namespace accumcl {

struct Fence {
  static constexpr const char* kName = "fence";
  static constexpr int kTypeId = OBJ_fence;
  static constexpr std::array<const char*, 7> kKeys = {"type",  "period", "duty", "color",
                                                       "position", "angle", "motion"};
  double period = 0;  // px
  double duty = 0.5;  // slat width / period, in [0, 1]

  static Fence parse(const ObjectFields& f, Vec2& position);
  bool coloured(const std::array<float, 3>& color) const;
  void append_data(RecordData&) const {}
  void pack(const ObjectPose& pose, RecordOffsets& offsets, ObjectRecord& r) const;
  Coverage cover(double dx, double dy, double angle) const;
  void pack_exact(ExactObject& r, ExactScene& scene) const;
  Box bounds() const;
};

}  // namespace accumcl
