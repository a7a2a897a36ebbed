// Scenes built in code, for every suite: one constructor per object type
// (the fields its description takes) and a scene of a size and objects.
#pragma once

#include "accumcl/scene.hpp"

#include <array>
#include <utility>
#include <vector>

namespace accumcl::testing {

// Motion at constant velocity (px/frame).
inline Motion velocity(double vx, double vy) {
  Motion m;
  m.velocity = {vx, vy};
  return m;
}

inline SceneObject with_shape(Shape shape, Vec2 position, Motion motion = {}) {
  SceneObject o;
  o.shape = std::move(shape);
  o.position = position;
  o.motion = motion;
  return o;
}

// Slats of duty*period every period px, a left edge at `edge`.
inline SceneObject fence(double period, double duty, Vec2 edge = {}, Motion motion = {}) {
  return with_shape(Fence{period, duty}, edge, motion);
}

inline SceneObject star(Vec2 centre, double radius, int spokes, Motion motion = {}) {
  return with_shape(Star{radius, spokes}, centre, motion);
}

inline SceneObject wheel(Vec2 centre, double radius, int spokes, double spoke_width,
                         double rim_width, double hub_radius, Motion motion = {}) {
  return with_shape(Wheel{radius, spokes, spoke_width, rim_width, hub_radius}, centre, motion);
}

// Vertices relative to `centre`.
inline SceneObject polygon(Vec2 centre, std::vector<Vec2> points, Motion motion = {}) {
  return with_shape(Polygon{std::move(points)}, centre, motion);
}

inline SceneObject sprite(Vec2 centre, Image image, Motion motion = {}) {
  return with_shape(ImageObject{"", std::move(image)}, centre, motion);
}

inline Scene scene(int width, int height, std::vector<SceneObject> objects,
                   std::array<float, 3> background = {0.0f, 0.0f, 0.0f}) {
  Scene s;
  s.width = width;
  s.height = height;
  s.background = background;
  s.objects = std::move(objects);
  s.channels = required_channels(s);
  return s;
}

}  // namespace accumcl::testing
