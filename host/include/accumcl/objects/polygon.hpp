// polygon: vertices relative to its centre (the mean of the points unless a
// "center" is given), filled with the even-odd rule, turning about the centre.
#pragma once

#include "accumcl/objects/object.hpp"

namespace accumcl {

struct Polygon {
  static constexpr const char* kName = "polygon";
  static constexpr int kTypeId = OBJ_polygon;
  static constexpr std::array<const char*, 6> kKeys = {"type",  "points", "center",
                                                       "color", "angle",  "motion"};
  std::vector<Vec2> points;  // relative to the object's position

  static Polygon parse(const ObjectFields& f, Vec2& position);
  bool coloured(const std::array<float, 3>& color) const;
  void append_data(RecordData& data) const;
  void pack(const ObjectPose& pose, RecordOffsets& offsets, ObjectRecord& r) const;
  Coverage cover(double dx, double dy, double angle) const;
  void pack_exact(ExactObject& r, ExactScene& scene) const;
  Box bounds() const;
};

// Even-odd point-in-polygon test.
bool inside_polygon(const std::vector<Vec2>& points, double x, double y);

}  // namespace accumcl
