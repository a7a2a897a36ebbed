// Hand-built worlds for the Mesa comparisons (test_mesa_3d, bench_mesa_3d):
// procedural solids with their normals, flat triangles placed in pixels
// under an orthographic camera of one scene unit per pixel, a checker
// texture. Plain geometry, no accumcl pipeline code.
#pragma once

#include "accumcl/world.hpp"

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <vector>

namespace accumcl::testing {

inline constexpr double kScenePi = 3.14159265358979323846;

// An orthographic camera at the origin looking down -z whose view is
// width x height scene units: scene point (x, y, -d) lands on image point
// (x + width/2, height/2 - y) (x right, y down), at eye distance d.
inline World pixel_ortho_world(int width, int height, double near = 1, double far = 65) {
  World w;
  w.camera.type = Projection::Orthographic;
  w.camera.xmag = width / 2.0;
  w.camera.ymag = height / 2.0;
  w.camera.near = near;
  w.camera.far = far;
  w.camera.position = {0, 0, 0};
  w.camera.target = {0, 0, -1};
  w.camera.up = {0, 1, 0};
  return w;
}

// Image point (x right, y down, pixels) at eye distance `depth` in
// pixel_ortho_world's scene units.
inline std::array<float, 3> pixel_point(int width, int height, double x, double y, double depth) {
  return {static_cast<float>(x - width / 2.0), static_cast<float>(height / 2.0 - y), static_cast<float>(-depth)};
}

inline MeshObject unlit_mesh(std::shared_ptr<MeshData> data, std::array<float, 4> color, const char* name = "mesh") {
  MeshObject m;
  m.name = name;
  Primitive p;
  p.data = std::move(data);
  p.lit = false;
  p.color = color;
  m.primitives.push_back(p);
  return m;
}

inline MeshObject lit_mesh(std::shared_ptr<MeshData> data, const Material& material, const char* name = "mesh") {
  MeshObject m;
  m.name = name;
  Primitive p;
  p.data = std::move(data);
  p.lit = true;
  p.material = material;
  m.primitives.push_back(p);
  return m;
}

// A UV sphere of radius r: `rings` x `segments` quads as triangles,
// counter-clockwise seen from outside, unit normals, uvs (u around, v down
// from the north pole).
inline std::shared_ptr<MeshData> uv_sphere(double r, int rings, int segments) {
  auto d = std::make_shared<MeshData>();
  for (int i = 0; i <= rings; ++i) {
    const double th = kScenePi * i / rings;
    for (int j = 0; j <= segments; ++j) {
      const double ph = 2 * kScenePi * j / segments;
      const double nx = std::sin(th) * std::cos(ph), ny = std::cos(th), nz = -std::sin(th) * std::sin(ph);
      d->positions.push_back({static_cast<float>(r * nx), static_cast<float>(r * ny), static_cast<float>(r * nz)});
      d->normals.push_back({static_cast<float>(nx), static_cast<float>(ny), static_cast<float>(nz)});
      d->uvs.push_back({static_cast<float>(static_cast<double>(j) / segments), static_cast<float>(static_cast<double>(i) / rings)});
    }
  }
  const auto at = [&](int i, int j) { return static_cast<std::uint32_t>(i * (segments + 1) + j); };
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      if (i != 0) d->triangles.push_back({at(i, j), at(i + 1, j), at(i, j + 1)});
      if (i != rings - 1) d->triangles.push_back({at(i, j + 1), at(i + 1, j), at(i + 1, j + 1)});
    }
  return d;
}

// A torus about the y axis: major radius R, minor r.
inline std::shared_ptr<MeshData> torus(double R, double r, int major, int minor) {
  auto d = std::make_shared<MeshData>();
  for (int i = 0; i <= major; ++i) {
    const double a = 2 * kScenePi * i / major;
    for (int j = 0; j <= minor; ++j) {
      const double b = 2 * kScenePi * j / minor;
      const double nx = std::cos(b) * std::cos(a), ny = std::sin(b), nz = -std::cos(b) * std::sin(a);
      const double cx = R * std::cos(a), cz = -R * std::sin(a);
      d->positions.push_back({static_cast<float>(cx + r * nx), static_cast<float>(r * ny), static_cast<float>(cz + r * nz)});
      d->normals.push_back({static_cast<float>(nx), static_cast<float>(ny), static_cast<float>(nz)});
    }
  }
  const auto at = [&](int i, int j) { return static_cast<std::uint32_t>(i * (minor + 1) + j); };
  for (int i = 0; i < major; ++i)
    for (int j = 0; j < minor; ++j) {
      d->triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      d->triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return d;
}

// A cube of half-size h, four vertices per face with the face's normal (so
// smooth and flat shading agree on it), uvs 0..1 per face.
inline std::shared_ptr<MeshData> cube(double h) {
  auto d = std::make_shared<MeshData>();
  const int axes[6][3] = {{0, 1, 2}, {0, 1, 2}, {1, 2, 0}, {1, 2, 0}, {2, 0, 1}, {2, 0, 1}};
  for (int f = 0; f < 6; ++f) {
    const double s = (f % 2 == 0) ? 1.0 : -1.0;
    const int u = axes[f][0], v = axes[f][1], n = axes[f][2];
    const auto base = static_cast<std::uint32_t>(d->positions.size());
    const double corners[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
    for (const auto& c : corners) {
      std::array<float, 3> p{}, nn{};
      p[static_cast<std::size_t>(u)] = static_cast<float>(h * c[0] * s);
      p[static_cast<std::size_t>(v)] = static_cast<float>(h * c[1]);
      p[static_cast<std::size_t>(n)] = static_cast<float>(h * s);
      nn[static_cast<std::size_t>(n)] = static_cast<float>(s);
      d->positions.push_back(p);
      d->normals.push_back(nn);
      d->uvs.push_back({static_cast<float>((c[0] + 1) / 2), static_cast<float>((1 - c[1]) / 2)});
    }
    d->triangles.push_back({base, base + 1, base + 2});
    d->triangles.push_back({base, base + 2, base + 3});
  }
  return d;
}

// An n x n checkerboard of two colours, `cells` cells across.
inline std::shared_ptr<Texture> checker_texture(int n, int cells, std::array<float, 4> a, std::array<float, 4> b,
                                                Wrap wrap = Wrap::Repeat) {
  auto t = std::make_shared<Texture>();
  t->path = "checker";
  t->width = n;
  t->height = n;
  t->wrap_s = wrap;
  t->wrap_t = wrap;
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) t->texels.push_back(((x * cells / n) + (y * cells / n)) % 2 == 0 ? a : b);
  return t;
}

}  // namespace accumcl::testing
