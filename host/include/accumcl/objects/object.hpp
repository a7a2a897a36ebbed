// What every object type's description shares: motion, the parsing
// interface the scene loader hands each type (no JSON here), and what a type
// gives the rasterizer (its record) and the reference renderer (its coverage).
//
// An object type is one struct, host/include/accumcl/objects/NAME.hpp, with
//   static constexpr const char* kName;                 its "type" in scenes
//   static constexpr int kTypeId;                       OBJ_NAME of object_records.h
//   static constexpr std::array<const char*, K> kKeys;  every key its JSON object takes
//   static NAME parse(const ObjectFields& f, Vec2& position);
//   bool coloured(const std::array<float, 3>& color) const;  needs RGB (not grey)
//   void append_data(RecordData& data) const;           points, texels: once per scene
//   void pack(const ObjectPose& pose, RecordOffsets& offsets, ObjectRecord& r) const;
//   Coverage cover(double dx, double dy, double angle) const;  the double-precision reference
//   void pack_exact(ExactObject& r, ExactScene& scene) const;  exact integration's record
//                                                       (reach: the bounds' farthest corner, unless it sets less)
//   Box bounds() const;                                 where it can cover anything (tile culling)
// and, where a bound needs the scene's size (the loader calls it when the
// type has it, no other type writes one),
//   SceneCheck check_in_scene(int width, int height) const;
// implemented in host/src/objects/NAME.cpp, plus its kernel function in
// kernels/objects/NAME.cl. docs/architecture.md has the whole list.
#pragma once

#include "accumcl/image_io.hpp"
#include "accumcl/object_records.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace accumcl {

// The scene as exact integration reads it (accumcl/exact.hpp): one
// ExactObject per object (its motion itself, in double) and the polygon
// points and texels they index.
struct ExactScene {
  std::vector<ExactObject> objects;
  std::vector<double> points;  // (x, y) pairs
  std::vector<float> texels;
  double background[3] = {0, 0, 0};
};

// A type's refusal that needs the whole scene: the key at fault and why;
// an empty `what` when there is none.
struct SceneCheck {
  std::string key;
  std::string what;
};

struct Vec2 {
  double x = 0;
  double y = 0;
};

// position(t) = p0 + v t + a t^2/2; angle(t) = theta0 + omega t + alpha t^2/2.
struct Motion {
  Vec2 velocity;                    // px/frame
  Vec2 acceleration;                // px/frame^2
  double angular_velocity = 0;      // turns/frame
  double angular_acceleration = 0;  // turns/frame^2
};

// An object's placement at one time: its reference point (the centre, or a
// point on a fence slat's left edge) and its angle in turns.
struct ObjectPose {
  Vec2 position;
  double angle = 0;
};

// The fields of one object in a scene file, as the loader gives them to the
// type's parse(). Every failure names the field's path ("objects[2].radius:
// expected a positive number, got -1") and throws InputError.
class ObjectFields {
 public:
  virtual ~ObjectFields() = default;
  virtual bool has(const char* key) const = 0;
  // The field's value as JSON text, for messages ("got 1.5").
  virtual std::string text(const char* key) const = 0;
  virtual std::string string(const char* key) const = 0;
  virtual double number(const char* key) const = 0;
  virtual double positive(const char* key) const = 0;
  virtual double non_negative(const char* key) const = 0;
  virtual std::int64_t integer(const char* key) const = 0;
  virtual Vec2 vec2(const char* key) const = 0;
  // An array of at least `min` points [x, y].
  virtual std::vector<Vec2> points(const char* key, std::size_t min) const = 0;
  // The image file the field names, relative to the scene file.
  virtual Image image(const char* key) const = 0;
  [[noreturn]] virtual void fail(const char* key, const std::string& what) const = 0;
};

// The largest scene the loader accepts (a device may allow less: the
// renderer checks its memory).
inline constexpr int kMaxSceneSide = 32768;
inline constexpr std::int64_t kMaxScenePixels = std::int64_t{1} << 28;

// Data the records point into, uploaded once per scene: polygon vertices as
// (x, y) pairs and image texels.
struct RecordData {
  std::vector<float> points;
  std::vector<float> texels;
};

// Where the next object's data starts in RecordData (a type that appends data
// advances its counter by what it appended).
struct RecordOffsets {
  std::int32_t point = 0;  // in points
  std::int32_t texel = 0;  // in floats
};

// An axis-aligned rectangle in px, closed: [x0, x1] x [y0, y1]. As a type's
// bounds() it is in the object's local frame (relative to its reference
// point, at angle 0) and holds every point the object can cover; `unbounded`
// for a type that covers points anywhere in the plane (the fence).
struct Box {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool unbounded = false;
};

// What an object does to a point (dx, dy) from its reference point when it
// stands at `angle` (turns): the reference renderer's inside-test, in double.
struct Coverage {
  bool covers = false;
  // true: the object's own colour; false: `rgb` (an image's texel).
  bool flat = true;
  std::array<double, 3> rgb{0, 0, 0};
  double alpha = 1.0;
};

}  // namespace accumcl
