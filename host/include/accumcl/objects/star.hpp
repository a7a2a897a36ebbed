// star: a Siemens star of `spokes` coloured sectors inside `radius` about its
// centre; sector k spans angles [k, k + 1/2) / spokes turns from the object's angle.
#pragma once

#include "accumcl/objects/object.hpp"

namespace accumcl {

struct Star {
  static constexpr const char* kName = "star";
  static constexpr int kTypeId = OBJ_star;
  static constexpr std::array<const char*, 7> kKeys = {"type",  "center", "radius", "spokes",
                                                       "color", "angle",  "motion"};
  double radius = 0;  // px
  int spokes = 0;

  static Star parse(const ObjectFields& f, Vec2& position);
  bool coloured(const std::array<float, 3>& color) const;
  void append_data(RecordData&) const {}
  void pack(const ObjectPose& pose, RecordOffsets& offsets, ObjectRecord& r) const;
  Coverage cover(double dx, double dy, double angle) const;
  void pack_exact(ExactObject& r, ExactScene& scene) const;
  Box bounds() const;
};

// The spoke count of a star or wheel: an integer in [1, 100000].
int parse_spokes(const ObjectFields& f);

}  // namespace accumcl
