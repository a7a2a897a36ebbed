// image (ImageObject: the scene's "image" type, the kernels' ImageRecord and
// kernels/objects/image.cl; accumcl::Image is its pixels): a sprite drawn at its nearest texel, centred on its position and
// turning about it; a 2nd (grey) or 4th (RGB) channel is alpha. In the scene
// file its "position" is the top-left corner at angle 0.
#pragma once

#include "accumcl/objects/object.hpp"

namespace accumcl {

struct ImageObject {
  static constexpr const char* kName = "image";
  static constexpr int kTypeId = OBJ_image;
  static constexpr std::array<const char*, 5> kKeys = {"type", "path", "position", "angle",
                                                       "motion"};
  std::string path;  // as written in the scene
  Image image;

  static ImageObject parse(const ObjectFields& f, Vec2& position);
  bool coloured(const std::array<float, 3>& color) const;
  void append_data(RecordData& data) const;
  void pack(const ObjectPose& pose, RecordOffsets& offsets, ObjectRecord& r) const;
  Coverage cover(double dx, double dy, double angle) const;
  void pack_exact(ExactObject& r, ExactScene& scene) const;
  Box bounds() const;
};

}  // namespace accumcl
