// Hand-made ScreenTriangles and a MeshRenderer over them, for the triangle
// rasterizer's suites (test_mesh_raster, test_mesh_render): what the vertex
// stage would hand the rasterizer, without a world.
#pragma once

#include "accumcl/mesh_renderer.hpp"
#include "accumcl/scene.hpp"

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <vector>

namespace accumcl::testing {

// A vertex at (x, y) in 1/256 px.
inline ScreenVertex fixed_vertex(std::int32_t x, std::int32_t y, float z = 0.5f,
                                 std::array<float, 4> color = {1, 1, 1, 1}, float inv_w = 1.0f,
                                 std::array<float, 2> uv = {0, 0}) {
  ScreenVertex v;
  v.x = x;
  v.y = y;
  v.z = z;
  v.inv_w = inv_w;
  v.color = color;
  v.uv = uv;
  return v;
}

inline ScreenTriangle flat_triangle(std::array<std::array<std::int32_t, 2>, 3> p, float z,
                                    std::array<float, 4> color) {
  ScreenTriangle t;
  for (std::size_t i = 0; i < 3; ++i) t.v[i] = fixed_vertex(p[i][0], p[i][1], z, color);
  return t;
}

// A scene of the frame's size and background, no objects (the triangles come
// from the test).
inline Scene mesh_test_scene(int width, int height, std::array<float, 3> background = {0, 0, 0}) {
  Scene s;
  s.width = width;
  s.height = height;
  s.background = background;
  return s;
}

// Triangles per mesh as a function of the pass.
using MeshesAt = std::function<std::vector<std::vector<ScreenTriangle>>(const PassView&)>;

inline std::unique_ptr<MeshRenderer> mesh_renderer(const Device& device, const Scene& scene,
                                                   const AccumConfig& config, int meshes,
                                                   std::vector<bool> moving, MeshesAt at,
                                                   std::vector<const Texture*> textures = {},
                                                   double rolling_shutter = 0) {
  MeshSceneInfo info;
  info.meshes = meshes;
  info.moving = std::move(moving);
  info.textures = std::move(textures);
  auto source = [at](int mesh, const PassView& view, std::vector<ScreenTriangle>& out,
                     PipelineStats& stats) {
    const auto all = at(view);
    for (const ScreenTriangle& t : all[static_cast<std::size_t>(mesh)]) {
      ScreenTriangle u = t;
      u.mesh = mesh;
      out.push_back(u);
    }
    stats.submitted += static_cast<std::int64_t>(all[static_cast<std::size_t>(mesh)].size());
    stats.drawn += static_cast<std::int64_t>(all[static_cast<std::size_t>(mesh)].size());
  };
  return std::make_unique<MeshRenderer>(device, scene, config, std::move(info), source, rolling_shutter);
}

}  // namespace accumcl::testing
