// Scenes: what the renderer draws. A plain description (no JSON here); the
// loader in scene.cpp builds it from a file. Format: shared/DESIGN.md,
// "Scenes", and docs/render.md.
//
// Units: pixels (origin top-left, x right, y down) and frames. Angles are in
// turns; a positive angle turns from +x towards +y, i.e. clockwise on screen.
#pragma once

#include "accumcl/image_io.hpp"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace accumcl {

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

enum class ObjectType { Fence, Star, Wheel, Polygon, Image };
std::string to_string(ObjectType type);

struct SceneObject {
  ObjectType type = ObjectType::Fence;
  std::array<float, 3> color{1.0f, 1.0f, 1.0f};  // linear; grey scenes use color[0]
  // fence: a point on a slat's left edge; star, wheel: the centre; polygon:
  // the centre it turns about (its points are relative to it); image: the
  // centre of the image (it turns about it).
  Vec2 position;
  double angle = 0;  // turns, at t = 0
  Motion motion;

  // fence: slats of width duty*period every `period` px, perpendicular to the
  // direction `angle` (0: vertical slats).
  double period = 0;
  double duty = 0.5;
  // star: `spokes` coloured sectors inside `radius`; wheel: `spokes` spokes of
  // `spoke_width`, a rim of `rim_width` inside `radius`, a hub of `hub_radius`.
  double radius = 0;
  int spokes = 0;
  double spoke_width = 0;
  double rim_width = 0;
  double hub_radius = 0;
  // polygon: vertices relative to `position` (filled with the even-odd rule).
  std::vector<Vec2> points;
  // image: the pixels (nearest texel; a 2nd or 4th channel is alpha).
  std::string path;
  accumcl::Image image;

  Vec2 position_at(double t) const {
    return {position.x + motion.velocity.x * t + 0.5 * motion.acceleration.x * t * t,
            position.y + motion.velocity.y * t + 0.5 * motion.acceleration.y * t * t};
  }
  double angle_at(double t) const {
    return angle + motion.angular_velocity * t + 0.5 * motion.angular_acceleration * t * t;
  }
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
};

// The largest scene the loader accepts (a device may allow less: the
// renderer checks its memory).
inline constexpr int kMaxSceneSide = 32768;
inline constexpr std::int64_t kMaxScenePixels = std::int64_t{1} << 28;

// Loads a scene file. Throws InputError naming the file and the JSON path of
// the first problem ("scene.json: objects[2].motion.velocity: expected an
// array of 2 numbers"). Image paths are relative to the scene file.
Scene load_scene(const std::string& path);
// The same from text; `base_dir` resolves image paths, `name` prefixes errors.
Scene parse_scene(const std::string& text, const std::string& base_dir = ".",
                  const std::string& name = "scene");

// Recomputes Scene::channels from its colours and images.
int required_channels(const Scene& scene);

}  // namespace accumcl
