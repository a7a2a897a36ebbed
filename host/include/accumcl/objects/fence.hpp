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
  // The finest period the rasterizer resolves in a width x height scene. Its
  // slat test reduces s = x cos a + y sin a modulo the period in fp32, and s
  // reaches width + height, where one fp32 step is 2^(e - 23) px (e =
  // floor(log2(width + height))): a period of 256 such steps keeps every
  // slat edge within 1/128 of a period (a 512 x 64 scene: 2^-6 px; 1920 x
  // 1080: 2^-4; 32768 x 32768: 2 px). A finer period once rendered a mean
  // of 0.93 for a half-duty fence (1e-6 px) or nothing (1e-46); the loader
  // refuses it (docs/reliability.md).
  static double min_period(int width, int height);
  // A period finer than min_period, refused at "period".
  SceneCheck check_in_scene(int width, int height) const;
  bool coloured(const std::array<float, 3>& color) const;
  void append_data(RecordData&) const {}
  void pack(const ObjectPose& pose, RecordOffsets& offsets, ObjectRecord& r) const;
  Coverage cover(double dx, double dy, double angle) const;
  void pack_exact(ExactObject& r, ExactScene& scene) const;
  Box bounds() const;
};

}  // namespace accumcl
