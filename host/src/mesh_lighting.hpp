// OpenGL 1.x's fixed-function lighting of one vertex in eye space (the GL
// 2.1 specification, section 2.14.1), in double: the triangle pipeline's
// per-vertex colour (mesh_pipeline.cpp). docs/render.md, "The triangle
// pipeline: host stage".
#pragma once

#include "accumcl/world.hpp"

#include <array>

namespace accumcl::detail {

// One light of the pass in eye space with the material's products folded in.
struct EyeLight {
  bool positional = false;
  Vec3 position{0, 0, 0};   // positional: the light's eye-space point
  Vec3 direction{0, 0, 1};  // directional: unit vector towards the light
  Vec3 ambient{0, 0, 0};    // a_cm * a_cli
  Vec3 diffuse{0, 0, 0};    // d_cm * d_cli
  Vec3 specular{0, 0, 0};   // s_cm * s_cli
  bool spot = false;        // spot_cutoff != 180
  Vec3 spot_direction{0, 0, -1};  // unit, eye space
  double spot_exponent = 0;
  double cos_cutoff = -1;
  double k0 = 1, k1 = 0, k2 = 0;  // attenuation (positional lights)
};

// What lighting one primitive's vertices at one pass needs.
struct Lighting {
  Vec3 base{0, 0, 0};  // e_cm + a_cm * a_cs
  std::array<EyeLight, kMaxLights> lights;
  int count = 0;
  double shininess = 0;
  bool local_viewer = false;
};

// The lights of `world` under the pass's world-to-eye `view` (as a GL
// program that called glLightfv under that modelview), for `material`.
Lighting prepare_lighting(const World& world, const Material& material, const Mat4& view);

// The colour (RGB, each clamped to [0, 1]) of a vertex at eye-space point
// `p` with unit eye-space normal `n` (a zero normal lights only the ambient
// and emission terms).
std::array<float, 3> light_vertex(const Lighting& lighting, const Vec3& p, const Vec3& n);

}  // namespace accumcl::detail
