// Scenes: what the renderer draws. A plain description (no JSON here); the
// loader in scene.cpp builds it from a file. Format: docs/render.md, "Scenes".
//
// Units: pixels (origin top-left, x right, y down) and frames. Angles are in
// turns; a positive angle turns from +x towards +y, i.e. clockwise on screen.
#pragma once

#include "accumcl/image_io.hpp"
#include "accumcl/objects.hpp"
#include "accumcl/world.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace accumcl {

// One object of a scene: its type's own description (`shape`, see
// accumcl/objects.hpp) and what every type has: colour, placement, motion.
struct SceneObject {
  Shape shape;
  std::array<float, 3> color{1.0f, 1.0f, 1.0f};  // linear; grey scenes use color[0]
  // fence: a point on a slat's left edge; star, wheel: the centre; polygon:
  // the centre it turns about (its points are relative to it); image: the
  // centre of the image (it turns about it).
  Vec2 position;
  double angle = 0;  // turns, at t = 0
  Motion motion;

  Vec2 position_at(double t) const {
    return {position.x + motion.velocity.x * t + 0.5 * motion.acceleration.x * t * t,
            position.y + motion.velocity.y * t + 0.5 * motion.acceleration.y * t * t};
  }
  double angle_at(double t) const {
    return angle + motion.angular_velocity * t + 0.5 * motion.angular_acceleration * t * t;
  }
  ObjectPose pose_at(double t) const { return {position_at(t), angle_at(t)}; }

  // The type's name in scene files: "fence", "star", ...
  const char* type_name() const;
  template <class T>
  const T* as() const { return std::get_if<T>(&shape); }
};

struct Scene {
  int width = 0;
  int height = 0;
  std::int64_t first_frame = 0;  // inclusive range of output frames
  std::int64_t last_frame = 0;
  std::array<float, 3> background{0.0f, 0.0f, 0.0f};
  // 1 when every colour (background, objects, images) is grey, else 3.
  int channels = 1;
  std::vector<SceneObject> objects;
  // A 3D scene (one with a `camera` key: accumcl/world.hpp) has its camera,
  // lights and meshes here and no 2D objects; a 2D scene has none.
  std::shared_ptr<const World> world;

  bool is_3d() const { return world != nullptr; }
};


// Loads a scene file. Throws InputError naming the file and the JSON path of
// the first problem ("scene.json: objects[2].motion.velocity: expected an
// array of 2 numbers"). Image paths are relative to the scene file.
Scene load_scene(const std::string& path);
// The same from text; `base_dir` resolves image paths, `name` prefixes errors.
Scene parse_scene(const std::string& text, const std::string& base_dir = ".",
                  const std::string& name = "scene");

// Recomputes Scene::channels from its colours and images (3 for a 3D scene).
int required_channels(const Scene& scene);

}  // namespace accumcl
