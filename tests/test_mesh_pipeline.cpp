// The triangle pipeline's host stage (accumcl/mesh_pipeline.hpp) against
// closed forms worked out here: gluPerspective and glOrtho positions, the
// jitter and the lens (accFrustum), the fixed-function lighting equation
// (GL 2.1, 2.14.1) for hand-set cases, flat shading's provoking vertex,
// culling, near-plane clipping, snapping and degenerate triangles.
#include "accumcl/mesh_pipeline.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <numbers>
#include <vector>

namespace accumcl {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr int kW = 256, kH = 128;

using P3 = std::array<float, 3>;

// A world with one mesh of one primitive, camera at the origin looking down
// -z (identity view) unless the test moves it.
World one_mesh(std::vector<P3> positions, std::vector<std::array<std::uint32_t, 3>> tris) {
  World w;
  w.camera.near = 1;
  w.camera.far = 100;
  w.camera.yfov = 90;
  auto d = std::make_shared<MeshData>();
  d->positions = std::move(positions);
  d->triangles = std::move(tris);
  MeshObject m;
  m.name = "test";
  Primitive p;
  p.data = d;
  p.color = {1, 1, 1, 1};
  m.primitives.push_back(p);
  w.meshes.push_back(m);
  return w;
}

MeshData& data_of(World& w, int mesh = 0) {
  return const_cast<MeshData&>(*w.meshes[mesh].primitives[0].data);
}

struct Stage {
  std::vector<ScreenTriangle> tris;
  PipelineStats stats;
};

Stage run(const World& w, const PassView& view = {}, int width = kW, int height = kH) {
  Stage r;
  vertex_stage(w, width, height, view, r.tris, r.stats);
  return r;
}

// Window position (x right, y down, px) of eye-space point e under
// gluPerspective(yfov, W/H, near, far) and the viewport, from the formulas.
std::array<double, 3> perspective_window(const Camera& c, double x, double y, double z, int width = kW,
                                         int height = kH) {
  const double t = std::tan(c.yfov * kPi / 360), aspect = double(width) / height;
  const double d = -z;  // distance in front of the eye
  const double xn = x / (d * t * aspect), yn = y / (d * t);
  const double zn = ((c.far + c.near) - 2 * c.far * c.near / d) / (c.far - c.near);
  return {(xn + 1) / 2 * width, (1 - yn) / 2 * height, (zn + 1) / 2};
}

// Window position through the pipeline's matrices (unsnapped).
std::array<double, 2> window_of(const World& w, const PassView& v, double x, double y, double z,
                                int width = kW, int height = kH) {
  const Mat4 pv = pass_projection(w.camera, width, height, v) * pass_view(w.camera, v);
  const Vec4 c = pv * Vec4{x, y, z, 1};
  return {(c[0] / c[3] + 1) / 2 * width, (1 - c[1] / c[3]) / 2 * height};
}

// A value away from a rounding tie of the 1/256 grid, so that the snapped
// value is certain.
void expect_snapped(std::int32_t got, double window) {
  const double s = window * 256;
  ASSERT_GT(std::fabs(s - std::floor(s) - 0.5), 0.01) << "test point too close to a tie";
  EXPECT_EQ(got, static_cast<std::int32_t>(std::lround(s))) << "window " << window;
}

const ScreenVertex* find_vertex(const Stage& r, std::int32_t x, std::int32_t y) {
  for (const auto& t : r.tris)
    for (const auto& v : t.v)
      if (v.x == x && v.y == y) return &v;
  return nullptr;
}

TEST(MeshPipeline, PerspectiveProjectsAsGluPerspective) {
  World w = one_mesh({{0.3f, -0.2f, -2.5f}, {1.7f, 0.4f, -7.25f}, {-2.1f, 1.3f, -4.0f}}, {{0, 1, 2}});
  w.camera.yfov = 50;
  w.camera.near = 0.5;
  w.camera.far = 20;
  const Stage r = run(w);
  ASSERT_EQ(r.tris.size(), 1u);
  const auto& d = data_of(w);
  for (int k = 0; k < 3; ++k) {
    const auto& p = d.positions[k];
    const auto e = perspective_window(w.camera, p[0], p[1], p[2]);
    expect_snapped(r.tris[0].v[k].x, e[0]);
    expect_snapped(r.tris[0].v[k].y, e[1]);
    EXPECT_NEAR(r.tris[0].v[k].z, e[2], 1e-7);
    EXPECT_FLOAT_EQ(r.tris[0].v[k].inv_w, static_cast<float>(-1.0 / double(p[2])));
  }
}

TEST(MeshPipeline, InfiniteFarPlaneIsTheLimit) {
  // glTF's infinite perspective: z_ndc = 1 - 2 near / distance.
  World w = one_mesh({{0.3f, -0.2f, -2.5f}, {1.7f, 0.4f, -7.25e6f}, {-2.1f, 1.3f, -4.0f}}, {{0, 1, 2}});
  w.camera.near = 0.5;
  w.camera.far = std::numeric_limits<double>::infinity();
  const Stage r = run(w);
  ASSERT_EQ(r.tris.size(), 1u);
  const auto& d = data_of(w);
  for (int k = 0; k < 3; ++k) {
    const double dist = -double(d.positions[k][2]);
    EXPECT_NEAR(r.tris[0].v[k].z, (2 - 1.0 / dist) / 2, 1e-7);
    expect_snapped(r.tris[0].v[k].x, perspective_window(w.camera, d.positions[k][0], 0, -dist)[0]);
  }
}

TEST(MeshPipeline, OrthographicProjectsAsGlOrtho) {
  World w = one_mesh({{0.3f, -0.2f, -2.5f}, {1.7f, 0.4f, -7.25f}, {-2.1f, 1.3f, -4.0f}}, {{0, 1, 2}});
  w.camera.type = Projection::Orthographic;
  w.camera.xmag = 3;
  w.camera.ymag = 2;
  w.camera.near = 1;
  w.camera.far = 9;
  const Stage r = run(w);
  ASSERT_EQ(r.tris.size(), 1u);
  const auto& d = data_of(w);
  for (int k = 0; k < 3; ++k) {
    const auto& p = d.positions[k];
    const double xw = (p[0] / 3.0 + 1) / 2 * kW, yw = (1 - p[1] / 2.0) / 2 * kH;
    const double zn = (-2 * double(p[2]) - 10) / 8;  // glOrtho's z row: -2/(f-n) z - (f+n)/(f-n)
    expect_snapped(r.tris[0].v[k].x, xw);
    expect_snapped(r.tris[0].v[k].y, yw);
    EXPECT_NEAR(r.tris[0].v[k].z, (zn + 1) / 2, 1e-7);
    EXPECT_EQ(r.tris[0].v[k].inv_w, 1.0f);
  }
}

// The jitter (dx, dy) moves the sample point dx px right and dy px down
// relative to the scene: a scene point lands at (x - dx, y - dy) of its
// unjittered window position, so the pixel sample that sees it moved by +dx,
// +dy in the scene.
TEST(MeshPipeline, JitterMovesTheSamplePointRightAndDown) {
  for (const Projection type : {Projection::Perspective, Projection::Orthographic}) {
    World w = one_mesh({{0, 0, -3}, {1, 0, -3}, {0, 1, -3}}, {{0, 1, 2}});
    w.camera.type = type;
    w.camera.xmag = 2.5;
    w.camera.ymag = 1.5;
    for (const auto& pt : {Vec3{0.3, -0.7, -2.0}, Vec3{-1.1, 0.4, -9.0}}) {
      const auto a = window_of(w, {}, pt[0], pt[1], pt[2]);
      PassView v;
      v.dx = 0.375;
      v.dy = -0.21875;
      const auto b = window_of(w, v, pt[0], pt[1], pt[2]);
      EXPECT_NEAR(b[0], a[0] - v.dx, 1e-9);
      EXPECT_NEAR(b[1], a[1] - v.dy, 1e-9);
    }
    // Snapped: a jitter of a whole number of steps moves by exactly that.
    const Stage r0 = run(w);
    PassView v;
    v.dx = 0.25;   // 64 steps
    v.dy = 0.125;  // 32 steps
    const Stage r1 = run(w, v);
    ASSERT_EQ(r0.tris.size(), 1u);
    ASSERT_EQ(r1.tris.size(), 1u);
    for (int k = 0; k < 3; ++k) {
      EXPECT_EQ(r1.tris[0].v[k].x, r0.tris[0].v[k].x - 64);
      EXPECT_EQ(r1.tris[0].v[k].y, r0.tris[0].v[k].y - 32);
    }
  }
}

TEST(MeshPipeline, LensKeepsTheFocusPlaneAndShiftsOthersByTheThinLensAmount) {
  World w = one_mesh({{0, 0, -3}, {1, 0, -3}, {0, 1, -3}}, {{0, 1, 2}});
  w.camera.yfov = 40;
  w.camera.aperture = 0.4;
  w.camera.focus = 5;
  PassView v;
  v.lu = 0.6;
  v.lv = -0.3;
  const double t = std::tan(20 * kPi / 180), aspect = double(kW) / kH;
  const double ex = v.lu * w.camera.aperture, ey = v.lv * w.camera.aperture;
  for (const auto& pt : {Vec3{0.4, -0.3, -5}, Vec3{-1.2, 0.7, -5}, Vec3{0.4, -0.3, -2},
                         Vec3{1.5, 0.2, -12}}) {
    const auto a = window_of(w, {}, pt[0], pt[1], pt[2]);
    const auto b = window_of(w, v, pt[0], pt[1], pt[2]);
    // Seen from the eye moved by e with the window sheared to keep the
    // focus plane: ndc moves by e (1/focus - 1/distance) / (tan * aspect).
    const double dist = -pt[2];
    const double shift_x = kW / 2.0 * ex * (1 / w.camera.focus - 1 / dist) / (t * aspect);
    const double shift_y = -kH / 2.0 * ey * (1 / w.camera.focus - 1 / dist) / t;
    EXPECT_NEAR(b[0] - a[0], shift_x, 1e-9);
    EXPECT_NEAR(b[1] - a[1], shift_y, 1e-9);
    if (dist == w.camera.focus) {
      EXPECT_NEAR(b[0], a[0], 1e-9);
      EXPECT_NEAR(b[1], a[1], 1e-9);
    } else {
      EXPECT_GT(std::hypot(b[0] - a[0], b[1] - a[1]), 0.1);
    }
  }
  // The eye itself moved: pass_view is T(-lu a, -lv a, 0) times the view.
  const Vec4 o = pass_view(w.camera, v) * Vec4{0, 0, 0, 1};
  EXPECT_NEAR(o[0], -ex, 1e-15);
  EXPECT_NEAR(o[1], -ey, 1e-15);
}

TEST(MeshPipeline, PosesAtThePassTime) {
  // Orthographic, one unit per pixel: x_w = x + W/2, y_w = H/2 - y.
  World w = one_mesh({{0, 0, -3}, {8, 0, -3}, {0, 8, -3}}, {{0, 1, 2}});
  w.camera.type = Projection::Orthographic;
  w.camera.xmag = kW / 2.0;
  w.camera.ymag = kH / 2.0;
  w.meshes[0].motion.velocity = {2, 0, 0};
  w.meshes[0].motion.acceleration = {0, 4, 0};
  PassView v;
  v.time = 1.5;  // x moves by 2 * 1.5 = 3, y by 4 * 1.5^2 / 2 = 4.5
  Stage r = run(w, v);
  ASSERT_EQ(r.tris.size(), 1u);
  EXPECT_EQ(r.tris[0].v[0].x, (kW / 2 + 3) * 256);
  EXPECT_EQ(r.tris[0].v[0].y, static_cast<std::int32_t>((kH / 2 - 4.5) * 256));
  // The camera moving the same way cancels it.
  w.camera.motion = w.meshes[0].motion;
  r = run(w, v);
  ASSERT_EQ(r.tris.size(), 1u);
  EXPECT_EQ(r.tris[0].v[0].x, kW / 2 * 256);
  EXPECT_EQ(r.tris[0].v[0].y, kH / 2 * 256);
}

TEST(MeshPipeline, EachPrimitiveTakesItsOwnNodesPlace) {
  // Two glTF primitives on two nodes (translated by (3, 0, 0) and, under a
  // parent translated by (0, 5, 0), by (0, 2, 0)); orthographic, one unit
  // per pixel.
  World w = one_mesh({{0, 0, -3}, {8, 0, -3}, {0, 8, -3}}, {{0, 1, 2}});
  w.camera.type = Projection::Orthographic;
  w.camera.xmag = kW / 2.0;
  w.camera.ymag = kH / 2.0;
  auto nodes = std::make_shared<std::vector<GltfNode>>(3);
  (*nodes)[0].translation = {3, 0, 0};
  (*nodes)[1].translation = {0, 5, 0};
  (*nodes)[2].translation = {0, 2, 0};
  (*nodes)[2].parent = 1;
  MeshObject& m = w.meshes[0];
  m.nodes = nodes;
  m.primitives.push_back(m.primitives[0]);
  m.primitives[0].node = 0;
  m.primitives[1].node = 2;
  const Stage r = run(w);
  ASSERT_EQ(r.tris.size(), 2u);
  EXPECT_EQ(r.tris[0].v[0].x, (kW / 2 + 3) * 256);
  EXPECT_EQ(r.tris[0].v[0].y, kH / 2 * 256);
  EXPECT_EQ(r.tris[1].v[0].x, kW / 2 * 256);
  EXPECT_EQ(r.tris[1].v[0].y, (kH / 2 - 7) * 256);
}

// --- lighting ------------------------------------------------------------

// One lit triangle whose vertex 0 sits at eye point p with normal n (the
// other two nearby, same normal), and its lit colour at vertex 0.
struct LitCase {
  World w;
  explicit LitCase(Vec3 p, Vec3 n) {
    w = one_mesh({{float(p[0]), float(p[1]), float(p[2])},
                  {float(p[0] + 0.5), float(p[1]), float(p[2])},
                  {float(p[0]), float(p[1] + 0.5), float(p[2])}},
                 {{0, 1, 2}});
    auto& d = data_of(w);
    for (int k = 0; k < 3; ++k) d.normals.push_back({float(n[0]), float(n[1]), float(n[2])});
    auto& prim = const_cast<Primitive&>(w.meshes[0].primitives[0]);
    prim.lit = true;
    prim.material.ambient = {0.1, 0.2, 0.3};
    prim.material.diffuse = {0.5, 0.6, 0.7};
    prim.material.specular = {0.3, 0.3, 0.2};
    prim.material.emission = {0.01, 0.02, 0.03};
    prim.material.shininess = 12;
    w.light_model.ambient = {0.2, 0.25, 0.3};
  }
  Material& material() { return const_cast<Primitive&>(w.meshes[0].primitives[0]).material; }
  std::array<float, 4> color0() {
    Stage r = run(w);
    EXPECT_EQ(r.tris.size(), 1u);
    if (r.tris.empty()) return {-1, -1, -1, -1};
    return r.tris[0].v[0].color;
  }
};

void expect_color(const std::array<float, 4>& got, const Vec3& want) {
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(got[k], std::fmin(std::fmax(want[k], 0.0), 1.0), 2e-7) << "channel " << k;
  EXPECT_EQ(got[3], 1.0f);
}

Vec3 lit_sum(const Material& m, const Vec3& global, const Light& l, double factor, double nl,
             double nh) {
  Vec3 c;
  for (int k = 0; k < 3; ++k) {
    const double spec = nl > 0 ? std::pow(nh, m.shininess) : 0;
    c[k] = m.emission[k] + m.ambient[k] * global[k] +
           factor * (m.ambient[k] * l.ambient[k] + std::fmax(nl, 0) * m.diffuse[k] * l.diffuse[k] +
                     spec * m.specular[k] * l.specular[k]);
  }
  return c;
}

TEST(MeshPipelineLighting, DirectionalLight) {
  LitCase c({0.2, -0.1, -3}, {0, 0, 1});
  Light l;
  l.position = {0, 1, 1, 0};  // towards (0, 1, 1) / sqrt 2
  l.ambient = {0.1, 0.1, 0.1};
  l.diffuse = {0.9, 0.8, 0.7};
  l.specular = {1, 1, 1};
  c.w.lights = {l};
  // n.L = 1/sqrt2; h = normalize((0, 1/sqrt2, 1 + 1/sqrt2)).
  const double r = 1 / std::sqrt(2.0);
  const double nh = (1 + r) / std::sqrt(r * r + (1 + r) * (1 + r));
  expect_color(c.color0(), lit_sum(c.material(), c.w.light_model.ambient, l, 1, r, nh));
}

TEST(MeshPipelineLighting, PositionalLightWithAttenuation) {
  LitCase c({0, 0, -3}, {0, 0, 1});
  Light l;
  l.position = {2, 0, -1, 1};  // d = (2, 0, 2), |d| = 2 sqrt 2
  l.constant_attenuation = 0.5;
  l.linear_attenuation = 0.25;
  l.quadratic_attenuation = 0.125;
  l.ambient = {0.3, 0.2, 0.1};
  c.w.lights = {l};
  const double dist = 2 * std::sqrt(2.0);
  const double att = 1 / (0.5 + 0.25 * dist + 0.125 * dist * dist);
  const double nl = 1 / std::sqrt(2.0);
  // h = normalize((1/sqrt2, 0, 1/sqrt2) + (0, 0, 1)).
  const double hx = nl, hz = nl + 1;
  const double nh = hz / std::hypot(hx, hz);
  expect_color(c.color0(), lit_sum(c.material(), c.w.light_model.ambient, l, att, nl, nh));
}

TEST(MeshPipelineLighting, LightPositionsAreInWorldCoordinates) {
  // The camera at (0, 0, 5) looking at the origin; a light at world
  // (0, 0, 3) is 3 units from a vertex at the world origin, straight on.
  LitCase c({0, 0, 0}, {0, 0, 1});
  c.w.camera.position = {0, 0, 5};
  c.w.camera.target = {0, 0, 0};
  Light l;
  l.position = {0, 0, 3, 1};
  l.constant_attenuation = 0;
  l.quadratic_attenuation = 1;  // 1 / 9
  c.w.lights = {l};
  expect_color(c.color0(), lit_sum(c.material(), c.w.light_model.ambient, l, 1.0 / 9, 1, 1));
  // A directional light along world +x lights a normal along world +x
  // fully, whatever the camera's turn (camera at +x looking at the origin).
  LitCase d({0, 0, 0}, {1, 0, 0});
  d.w.camera.position = {4, 0, 0};
  d.w.camera.target = {0, 0, 0};
  const_cast<MeshData&>(*d.w.meshes[0].primitives[0].data).positions = {
      {0, 0, 0}, {0, 0, -0.5f}, {0, 0.5f, 0}};
  l = Light{};
  l.position = {1, 0, 0, 0};
  d.w.lights = {l};
  // Eye space: light (0, 0, 1), normal (0, 0, 1): n.L = n.h = 1.
  expect_color(d.color0(), lit_sum(d.material(), d.w.light_model.ambient, l, 1, 1, 1));
}

TEST(MeshPipelineLighting, SpotLightCone) {
  Light l;
  l.position = {0, 0, 0, 1};
  l.spot_direction = {0, 0, -1};
  l.spot_cutoff = 30;
  l.spot_exponent = 2;
  l.ambient = {0.2, 0.2, 0.2};
  for (const double deg : {0.0, 20.0, 40.0}) {
    const double a = deg * kPi / 180;
    // The vertex at angle `deg` off the axis, distance 3, facing the light.
    const Vec3 p{3 * std::sin(a), 0, -3 * std::cos(a)};
    const Vec3 n{-std::sin(a), 0, std::cos(a)};
    LitCase c(p, n);
    c.w.lights = {l};
    const double spot = deg < 30 ? std::pow(std::cos(a), 2) : 0;
    // L = n; h = normalize(n + (0, 0, 1)).
    const double nh = (n[0] * n[0] + n[2] * (n[2] + 1)) / std::hypot(n[0], n[2] + 1);
    expect_color(c.color0(), lit_sum(c.material(), c.w.light_model.ambient, l, spot, 1, nh));
  }
}

TEST(MeshPipelineLighting, LocalViewer) {
  LitCase c({1, 0, -3}, {0, 0, 1});
  Light l;
  l.position = {0, 0, 1, 0};
  c.w.lights = {l};
  c.material().shininess = 10;
  c.w.light_model.local_viewer = true;
  // h = normalize((0, 0, 1) + (-1, 0, 3) / sqrt 10).
  const double s = std::sqrt(10.0);
  const double hx = -1 / s, hz = 1 + 3 / s;
  const double nh = hz / std::hypot(hx, hz);
  expect_color(c.color0(), lit_sum(c.material(), c.w.light_model.ambient, l, 1, 1, nh));
  c.w.light_model.local_viewer = false;  // h = (0, 0, 1)
  expect_color(c.color0(), lit_sum(c.material(), c.w.light_model.ambient, l, 1, 1, 1));
}

TEST(MeshPipelineLighting, TwoSidedLightingLightsBackFacesWithTheNegatedNormal) {
  // A clockwise (back-facing) triangle whose normal points away from the
  // viewer; the light comes from the viewer's side.
  LitCase c({0, 0, -3}, {0, 0, -1});
  auto& d = data_of(c.w);
  std::swap(d.positions[1], d.positions[2]);
  Light l;
  l.position = {0, 0, 1, 0};
  c.w.lights = {l};
  const Vec3 g = c.w.light_model.ambient;
  // One-sided: the front colour, n.L = -1: no diffuse, no specular.
  expect_color(c.color0(), lit_sum(c.material(), g, l, 1, -1, 0));
  c.w.light_model.two_side = true;  // the back colour: n = (0, 0, 1)
  expect_color(c.color0(), lit_sum(c.material(), g, l, 1, 1, 1));
  // A front-facing triangle keeps the front colour with two-sided lighting.
  std::swap(d.positions[1], d.positions[2]);
  for (auto& n : d.normals) n = {0, 0, 1};
  expect_color(c.color0(), lit_sum(c.material(), g, l, 1, 1, 1));
}

TEST(MeshPipelineLighting, NormalsByTheInverseTransposeNormalised) {
  // Scale x by 2: a normal (1, 1, 0)/sqrt2 becomes (1/2, 1, 0) normalised.
  LitCase c({0, 0, 0}, {1 / std::sqrt(2.0), 1 / std::sqrt(2.0), 0});
  c.w.meshes[0].translation = {0, 0, -4};
  c.w.meshes[0].scale = {2, 1, 1};
  Light l;
  l.position = {0, 1, 0, 0};
  l.specular = {0, 0, 0};
  c.w.lights = {l};
  const double nl = 1 / std::hypot(0.5, 1.0);
  expect_color(c.color0(), lit_sum(c.material(), c.w.light_model.ambient, l, 1, nl, 0));
}

TEST(MeshPipelineLighting, WithoutNormalsTheFaceNormalIsUsed) {
  LitCase c({0, 0, -3}, {0, 0, 1});
  data_of(c.w).normals.clear();
  // Tilt the triangle: vertices (0,0,-3), (0.5,0,-3), (0,0.5,-2.5): its
  // counter-clockwise normal is (0, -1, 1)/sqrt2.
  data_of(c.w).positions[2] = {0, 0.5f, -2.5f};
  Light l;
  l.position = {0, 0, 1, 0};
  c.w.lights = {l};
  const double r = 1 / std::sqrt(2.0);
  // h = (0, 0, 1): n.h = 1/sqrt2.
  expect_color(c.color0(), lit_sum(c.material(), c.w.light_model.ambient, l, 1, r, r));
}

TEST(MeshPipelineLighting, ZeroNormalAndInfiniteAttenuationStayFinite) {
  // A zero normal: ambient and emission only.
  LitCase c({0, 0, -3}, {0, 0, 0});
  Light l;
  l.position = {0, 0, 1, 0};
  l.ambient = {0.1, 0.1, 0.1};
  c.w.lights = {l};
  expect_color(c.color0(), lit_sum(c.material(), c.w.light_model.ambient, l, 1, 0, 0));
  // Every attenuation coefficient zero, the light at the vertex: 1/0 times
  // a zero term in the green channel. Each channel is a number in [0, 1].
  LitCase d({0, 0, -3}, {0, 0, 1});
  l.position = {0, 0, -3, 1};
  l.constant_attenuation = 0;
  l.ambient = {0.1, 0, 0.1};
  l.diffuse = {1, 0, 1};
  l.specular = {0, 0, 0};
  d.w.lights = {l};
  for (const float v : d.color0()) {
    EXPECT_TRUE(std::isfinite(v));
    EXPECT_GE(v, 0.0f);
    EXPECT_LE(v, 1.0f);
  }
}

TEST(MeshPipelineLighting, FaceNormalPointsOutOfTheFrontFace) {
  // A counter-clockwise triangle facing the viewer, lit from the viewer's
  // side: with "ccw" front faces its face normal faces the light (full
  // diffuse); with "cw" the front is the far side and the normal faces away.
  LitCase c({0, 0, -3}, {0, 0, 1});
  data_of(c.w).normals.clear();
  Light l;
  l.position = {0, 0, 1, 0};
  c.w.lights = {l};
  const Vec3 g = c.w.light_model.ambient;
  expect_color(c.color0(), lit_sum(c.material(), g, l, 1, 1, 1));
  c.w.meshes[0].front_face = FrontFace::Cw;
  expect_color(c.color0(), lit_sum(c.material(), g, l, 1, -1, 0));
}

// --- shading, culling, clipping, snapping -----------------------------------

TEST(MeshPipeline, TrianglesSharingAClippedEdgeShareItsNewVertex) {
  // Quads (a, b, c, d) split along a-c, each crossing the near plane on
  // a-c; the vertex where a-c meets the plane must come out the same from
  // both triangles (a crack otherwise), whichever way each walks the edge.
  World w = one_mesh({}, {});
  auto& d = data_of(w);
  std::uint32_t seed = 12345;
  auto next = [&] {
    seed = seed * 1664525u + 1013904223u;
    return (seed >> 8) / double(1 << 24);
  };
  for (int q = 0; q < 200; ++q) {
    const auto base = static_cast<std::uint32_t>(d.positions.size());
    const float x = float(next() * 2 - 1), y = float(next() * 2 - 1);
    d.positions.push_back({x, y, float(-0.2 - next() * 0.7)});             // a: before near
    d.positions.push_back({x + 1.3f, y + float(next()), float(-2 - next())});  // b
    d.positions.push_back({x + float(next()), y + 1.1f, float(-1.5 - next() * 3)});  // c: beyond
    d.positions.push_back({x - 0.9f, y + float(next()), float(-2 - next())});  // d
    d.triangles.push_back({base, base + 1, base + 2});  // walks a -> c as c, a
    d.triangles.push_back({base, base + 2, base + 3});  // walks a -> c
  }
  const Stage r = run(w);
  ASSERT_GT(r.tris.size(), 400u);
  // Collect the snapped vertices of each quad's pieces by the triangle they
  // came from: the two triangles of a quad must share exactly the clipped
  // a-c vertex and c (both in every case here).
  std::size_t i = 0;
  int shared_ok = 0;
  for (int q = 0; q < 200; ++q) {
    std::vector<std::pair<std::int32_t, std::int32_t>> first, second;
    for (int k = 0; k < 2; ++k) {
      auto& set = k == 0 ? first : second;
      // Each triangle is cut into a quadrilateral (two pieces) or a triangle.
      const std::size_t pieces = (i + 1 < r.tris.size() && r.tris[i + 1].v[0].x == r.tris[i].v[0].x &&
                                  r.tris[i + 1].v[0].y == r.tris[i].v[0].y)
                                     ? 2
                                     : 1;
      for (std::size_t p = 0; p < pieces; ++p, ++i)
        for (const auto& v : r.tris[i].v) set.emplace_back(v.x, v.y);
    }
    int common = 0;
    std::sort(first.begin(), first.end());
    first.erase(std::unique(first.begin(), first.end()), first.end());
    std::sort(second.begin(), second.end());
    second.erase(std::unique(second.begin(), second.end()), second.end());
    for (const auto& v : first) common += std::binary_search(second.begin(), second.end(), v);
    shared_ok += common == 2;
  }
  EXPECT_EQ(i, r.tris.size());
  EXPECT_EQ(shared_ok, 200);
}

TEST(MeshPipeline, UnlitColourTimesVertexColours) {
  World w = one_mesh({{0, 0, -3}, {1, 0, -3}, {0, 1, -3}}, {{0, 1, 2}});
  const_cast<Primitive&>(w.meshes[0].primitives[0]).color = {0.5f, 0.25f, 1, 0.8f};
  data_of(w).colors = {{1, 0, 0, 1}, {0, 1, 0, 0.5f}, {0.5f, 0.5f, 0.5f, 1}};
  const Stage r = run(w);
  ASSERT_EQ(r.tris.size(), 1u);
  EXPECT_EQ(r.tris[0].v[0].color, (std::array<float, 4>{0.5f, 0, 0, 0.8f}));
  EXPECT_EQ(r.tris[0].v[1].color, (std::array<float, 4>{0, 0.25f, 0, 0.4f}));
  EXPECT_EQ(r.tris[0].v[2].color, (std::array<float, 4>{0.25f, 0.125f, 0.5f, 0.8f}));
}

TEST(MeshPipeline, FlatShadingTakesTheLastVertexColour) {
  World w = one_mesh({{0, 0, -3}, {1, 0, -3}, {0, 1, -3}}, {{0, 1, 2}});
  data_of(w).colors = {{1, 0, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 1}};
  w.meshes[0].shading = Shading::Flat;
  Stage r = run(w);
  ASSERT_EQ(r.tris.size(), 1u);
  for (const auto& v : r.tris[0].v) EXPECT_EQ(v.color, (std::array<float, 4>{0, 0, 1, 1}));
  // Clipped by the near plane (vertex 0 behind it): every piece keeps the
  // original's last vertex's colour.
  data_of(w).positions = {{0, -1, -0.5f}, {-1, -1, -3}, {1, -1, -3}};
  r = run(w);
  ASSERT_EQ(r.tris.size(), 2u);
  for (const auto& t : r.tris)
    for (const auto& v : t.v) EXPECT_EQ(v.color, (std::array<float, 4>{0, 0, 1, 1}));
}

TEST(MeshPipeline, CullingFollowsFrontFaceAndCullFace) {
  // Counter-clockwise as GL sees it (x right, y up).
  World w = one_mesh({{0, 0, -3}, {1, 0, -3}, {0, 1, -3}}, {{0, 1, 2}, {0, 2, 1}});
  struct Case {
    FrontFace face;
    FaceCull cull;
    int drawn;                // of the two triangles
    std::uint32_t survivor;   // second index of the one drawn (1: the ccw one)
  };
  for (const Case c : {Case{FrontFace::Ccw, FaceCull::None, 2, 0}, Case{FrontFace::Ccw, FaceCull::Back, 1, 1},
                       Case{FrontFace::Ccw, FaceCull::Front, 1, 2}, Case{FrontFace::Cw, FaceCull::Back, 1, 2},
                       Case{FrontFace::Cw, FaceCull::Front, 1, 1},
                       Case{FrontFace::Ccw, FaceCull::FrontAndBack, 0, 0}}) {
    w.meshes[0].front_face = c.face;
    w.meshes[0].cull = c.cull;
    const Stage r = run(w);
    ASSERT_EQ(static_cast<int>(r.tris.size()), c.drawn);
    EXPECT_EQ(r.stats.culled, 2 - c.drawn);
    EXPECT_EQ(r.stats.submitted, 2);
    EXPECT_EQ(r.stats.drawn, c.drawn);
    if (c.drawn == 1) {
      // Vertex 1 of the survivor is world (1, 0) when it is the ccw one.
      const auto ccw_x = static_cast<std::int32_t>(std::lround(perspective_window(w.camera, 1, 0, -3)[0] * 256));
      EXPECT_EQ(r.tris[0].v[1].x == ccw_x, c.survivor == 1);
    }
  }
}

TEST(MeshPipeline, FacingIsTheSnappedTriangles) {
  // Orthographic, one unit per pixel (GL's y up). In 1/256-px steps:
  // A (0, 0), B (1000, 0.6), C (500, 0.4) is counter-clockwise (C lies 0.1
  // above AB), but snapped, B (1000, 1) and C (500, 0) make it clockwise:
  // the rasterizer draws a back face.
  const float s = 1.0f / 256;
  World w = one_mesh({{0, 0, -2}, {1000 * s, 0.6f * s, -2}, {500 * s, 0.4f * s, -2}}, {{0, 1, 2}});
  w.camera.type = Projection::Orthographic;
  w.camera.xmag = 32;
  w.camera.ymag = 32;
  Stage r = run(w, {}, 64, 64);
  ASSERT_EQ(r.tris.size(), 1u);
  EXPECT_EQ(r.tris[0].v[1].y, 32 * 256 - 1);  // B snapped up one step (y down here)
  EXPECT_EQ(r.tris[0].v[2].y, 32 * 256);      // C snapped down onto the line y = 0
  w.meshes[0].cull = FaceCull::Back;
  r = run(w, {}, 64, 64);
  EXPECT_TRUE(r.tris.empty());
  EXPECT_EQ(r.stats.culled, 1);
  EXPECT_EQ(r.stats.degenerate, 0);
  w.meshes[0].cull = FaceCull::Front;
  r = run(w, {}, 64, 64);
  EXPECT_EQ(r.tris.size(), 1u);
}

TEST(MeshPipeline, NearPlaneClipYieldsTheCutPolygon) {
  // In the plane y = -1: A (z = -0.5) is in front of the near plane (n = 1),
  // B and C behind... of it, at z = -3. Edges AB and AC cross z = -1 at
  // s = 0.2 from A: (-+0.2, -1, -1).
  World w = one_mesh({{0, -1, -0.5f}, {-1, -1, -3}, {1, -1, -3}}, {{0, 1, 2}});
  w.camera.yfov = 90;
  data_of(w).colors = {{1, 0, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 1}};
  const int W = 256, H = 256;
  const Stage r = run(w, {}, W, H);
  ASSERT_EQ(r.tris.size(), 2u);
  EXPECT_EQ(r.stats.drawn, 2);
  // The quad P1 (-0.2, -1, -1), B, C, P2 (0.2, -1, -1) in the window.
  const auto p1 = perspective_window(w.camera, -0.2, -1, -1, W, H);
  const auto b = perspective_window(w.camera, -1, -1, -3, W, H);
  const auto c = perspective_window(w.camera, 1, -1, -3, W, H);
  const auto p2 = perspective_window(w.camera, 0.2, -1, -1, W, H);
  // A trapezoid with horizontal parallel sides.
  const double area = ((p2[0] - p1[0]) + (c[0] - b[0])) / 2 * (p1[1] - b[1]);
  double got = 0;
  for (const auto& t : r.tris) {
    const double ex = t.v[1].x - t.v[0].x, ey = t.v[1].y - t.v[0].y;
    const double fx = t.v[2].x - t.v[0].x, fy = t.v[2].y - t.v[0].y;
    got += std::fabs(ex * fy - fx * ey) / 2 / (256.0 * 256.0);
  }
  EXPECT_NEAR(got, area, 1.0);  // each vertex within 1/512 px of its place
  // The new vertices, snapped, with attributes interpolated in clip space
  // (here linear in eye space too): P1 = 0.8 A + 0.2 B.
  const ScreenVertex* v1 = find_vertex(r, static_cast<std::int32_t>(std::lround(p1[0] * 256)),
                                       static_cast<std::int32_t>(std::lround(p1[1] * 256)));
  const ScreenVertex* v2 = find_vertex(r, static_cast<std::int32_t>(std::lround(p2[0] * 256)),
                                       static_cast<std::int32_t>(std::lround(p2[1] * 256)));
  ASSERT_NE(v1, nullptr);
  ASSERT_NE(v2, nullptr);
  EXPECT_NEAR(v1->color[0], 0.8, 1e-6);
  EXPECT_NEAR(v1->color[1], 0.2, 1e-6);
  EXPECT_NEAR(v2->color[0], 0.8, 1e-6);
  EXPECT_NEAR(v2->color[2], 0.2, 1e-6);
  EXPECT_NEAR(v1->inv_w, 1.0, 1e-6);
  EXPECT_NEAR(v1->z, 0.0, 1e-6);  // on the near plane
  // Wholly behind the near plane: clipped, nothing drawn.
  data_of(w).positions = {{0, 0, -0.5f}, {1, 0, -0.5f}, {0, 1, 0.5f}};
  const Stage behind = run(w, {}, W, H);
  EXPECT_TRUE(behind.tris.empty());
  EXPECT_EQ(behind.stats.clipped, 1);
}

TEST(MeshPipeline, FarPlaneClipsToo) {
  World w = one_mesh({{0, 0, -50}, {10, 0, -150}, {0, 10, -150}}, {{0, 1, 2}});
  const Stage r = run(w);
  ASSERT_FALSE(r.tris.empty());
  for (const auto& t : r.tris)
    for (const auto& v : t.v) EXPECT_GE(v.inv_w, 0.01f * (1 - 1e-6f)) << "a vertex beyond far (w > 100)";
  data_of(w).positions = {{0, 0, -150}, {1, 0, -150}, {0, 1, -150}};
  EXPECT_EQ(run(w).stats.clipped, 1);
}

TEST(MeshPipeline, GuardBandKeepsCoordinatesInRangeAndCoverageUnchanged) {
  // An orthographic camera of one unit per pixel; a triangle reaching
  // 10^8 px to the right is cut at the guard band. Every pixel centre of
  // the frame is inside the pieces exactly where it is inside the original.
  World w = one_mesh({{-100, -50, -2}, {1e8f, 10, -2}, {-100, 50, -2}}, {{0, 1, 2}});
  w.camera.type = Projection::Orthographic;
  w.camera.xmag = kW / 2.0;
  w.camera.ymag = kH / 2.0;
  const Stage r = run(w);
  ASSERT_FALSE(r.tris.empty());
  for (const auto& t : r.tris)
    for (const auto& v : t.v) {
      EXPECT_LE(std::abs(v.x), 1 << 28);
      EXPECT_LE(std::abs(v.y), 1 << 28);
    }
  // Orientation-free point-in-triangle on the snapped pieces.
  auto inside = [](const ScreenTriangle& t, double x, double y) {
    double s[3];
    for (int k = 0; k < 3; ++k) {
      const auto& a = t.v[k];
      const auto& b = t.v[(k + 1) % 3];
      s[k] = (double(b.x) - a.x) * (y - a.y) - (double(b.y) - a.y) * (x - a.x);
    }
    return (s[0] > 0 && s[1] > 0 && s[2] > 0) || (s[0] < 0 && s[1] < 0 && s[2] < 0);
  };
  int differ = 0, checked = 0;
  for (int py = 0; py < kH; ++py)
    for (int px = 0; px < kW; ++px) {
      // The original in window px: (x + W/2, H/2 - y).
      const double x = px + 0.5, y = py + 0.5;
      const double ax = -100 + kW / 2.0, ay = kH / 2.0 + 50, bx = 1e8 + kW / 2.0, by = kH / 2.0 - 10;
      const double cx = -100 + kW / 2.0, cy = kH / 2.0 - 50;
      const double e0 = (bx - ax) * (y - ay) - (by - ay) * (x - ax);
      const double e1 = (cx - bx) * (y - by) - (cy - by) * (x - bx);
      const double e2 = (ax - cx) * (y - cy) - (ay - cy) * (x - cx);
      const bool want = (e0 > 0 && e1 > 0 && e2 > 0) || (e0 < 0 && e1 < 0 && e2 < 0);
      bool got = false;
      for (const auto& t : r.tris) got |= inside(t, x * 256, y * 256);
      differ += want != got;
      ++checked;
    }
  EXPECT_EQ(differ, 0) << "of " << checked;
}

TEST(MeshPipeline, SnapsToTheNearestStepTiesToEven) {
  // Orthographic, one unit per pixel, frame 64 x 64: x_w = x + 32, y_w = 32 - y.
  World w = one_mesh({}, {{0, 1, 2}});
  w.camera.type = Projection::Orthographic;
  w.camera.xmag = 32;
  w.camera.ymag = 32;
  struct Case {
    double window;
    std::int32_t snapped;
  };
  for (const Case c : {Case{10 + 1.0 / 512, 2560}, Case{10 + 3.0 / 512, 2562}, Case{10 + 1.0 / 1024, 2560},
                       Case{10 + 3.0 / 1024, 2561}, Case{10 - 1.0 / 512, 2560}}) {
    const float x = static_cast<float>(c.window - 32);
    const float y = static_cast<float>(32 - c.window);
    ASSERT_EQ(double(x) + 32, c.window);  // exact in float
    data_of(w).positions = {{x, y, -2}, {x + 20, y, -2}, {x, y + 20, -2}};
    const Stage r = run(w, {}, 64, 64);
    ASSERT_EQ(r.tris.size(), 1u);
    EXPECT_EQ(r.tris[0].v[0].x, c.snapped) << "x_w " << c.window;
    EXPECT_EQ(r.tris[0].v[0].y, c.snapped) << "y_w " << c.window;
  }
}

TEST(MeshPipeline, DegenerateTrianglesAreSkippedAndCounted) {
  const float nan = std::numeric_limits<float>::quiet_NaN();
  World w = one_mesh({{0, 0, -3}, {1, 0, -3}, {2, 0, -3},            // collinear
                      {0, 0, -3}, {1e-5f, 0, -3}, {0, 1e-5f, -3},    // within a step
                      {0, 0, -3}, {nan, 0, -3}, {0, 1, -3},          // NaN
                      {0, 0, -3}, {1, 0, -3}, {0, 1, -3}},           // a good one
                     {{0, 1, 2}, {3, 4, 5}, {6, 7, 8}, {9, 10, 11},
                      {9, 10, 12}});  // an index past the positions (the loader refuses it)
  const Stage r = run(w);
  EXPECT_EQ(r.stats.submitted, 5);
  EXPECT_EQ(r.stats.degenerate, 4);
  EXPECT_EQ(r.stats.drawn, 1);
  EXPECT_EQ(r.tris.size(), 1u);
}

TEST(MeshPipeline, TextureTableInOrderFirstMet) {
  World w = one_mesh({{0, 0, -3}, {1, 0, -3}, {0, 1, -3}}, {{0, 1, 2}});
  auto t1 = std::make_shared<Texture>(), t2 = std::make_shared<Texture>();
  Primitive p = w.meshes[0].primitives[0];
  p.texture = t2;
  w.meshes[0].primitives[0].texture = t2;
  w.meshes[0].primitives.push_back(p);  // t2 again
  MeshObject m2 = w.meshes[0];
  m2.primitives[0].texture = t1;
  m2.primitives[1].texture = nullptr;
  w.meshes.push_back(m2);
  const auto table = texture_table(w);
  ASSERT_EQ(table.size(), 2u);
  EXPECT_EQ(table[0], t2.get());
  EXPECT_EQ(table[1], t1.get());
  const Stage r = run(w);
  ASSERT_EQ(r.tris.size(), 4u);
  EXPECT_EQ(r.tris[0].texture, 0);
  EXPECT_EQ(r.tris[1].texture, 0);
  EXPECT_EQ(r.tris[2].texture, 1);
  EXPECT_EQ(r.tris[3].texture, -1);
  EXPECT_EQ(r.tris[2].mesh, 1);
  // One mesh alone indexes the same table.
  std::vector<ScreenTriangle> one;
  PipelineStats stats;
  vertex_stage_mesh(w, 1, kW, kH, {}, one, stats);
  ASSERT_EQ(one.size(), 2u);
  EXPECT_EQ(one[0].texture, 1);
  EXPECT_EQ(one[0].mesh, 1);
}

TEST(MeshPipeline, ScreenBoundsHoldEveryVertexAndAreUnboundedBehindTheEye) {
  World w = one_mesh({{0.3f, -0.2f, -2.5f}, {1.7f, 0.4f, -7.25f}, {-2.1f, 1.3f, -4.0f}}, {{0, 1, 2}});
  w.camera.yfov = 60;
  PassView v;
  v.dx = 0.3;
  const Stage r = run(w, v);
  const Box b = mesh_screen_bounds(w, 0, kW, kH, v);
  ASSERT_EQ(r.tris.size(), 1u);
  for (const auto& p : r.tris[0].v) {
    EXPECT_GE(p.x / 256.0, b.x0);
    EXPECT_LE(p.x / 256.0, b.x1);
    EXPECT_GE(p.y / 256.0, b.y0);
    EXPECT_LE(p.y / 256.0, b.y1);
  }
  EXPECT_LT(b.x1 - b.x0, kW);  // and it is not the whole frame
  // A vertex behind the near plane: unbounded.
  data_of(w).positions[2] = {0, 0, 1};
  EXPECT_TRUE(mesh_screen_bounds(w, 0, kW, kH, v).unbounded);
  // Wholly to the left of the view: empty once the samples' reach is
  // given; without it, the box, left of the frame.
  data_of(w).positions = {{-50, 0, -3}, {-49, 0, -3}, {-50, 1, -3}};
  const Box left = mesh_screen_bounds(w, 0, kW, kH, v);
  EXPECT_FALSE(left.unbounded);
  EXPECT_LT(left.x1, 0);
  EXPECT_LE(left.x0, left.x1);
  v.reach = 1;
  const Box none = mesh_screen_bounds(w, 0, kW, kH, v);
  EXPECT_GT(none.x0, none.x1);
}

TEST(MeshPipeline, TrianglesWithinTheSamplesReachOfTheFrameAreKept) {
  // Orthographic, one unit per pixel: a triangle 0.1 to 0.8 px left of the
  // frame can be seen by samples reaching 1 px out, not by ones at the
  // pixel centres (reach 0).
  World w = one_mesh({{-kW / 2.0f - 0.8f, 0, -2}, {-kW / 2.0f - 0.1f, 0, -2}, {-kW / 2.0f - 0.8f, 5, -2}},
                     {{0, 1, 2}});
  w.camera.type = Projection::Orthographic;
  w.camera.xmag = kW / 2.0;
  w.camera.ymag = kH / 2.0;
  PassView v;  // reach infinite: kept
  EXPECT_EQ(run(w, v).tris.size(), 1u);
  v.reach = 1;
  EXPECT_EQ(run(w, v).tris.size(), 1u);
  EXPECT_LE(mesh_screen_bounds(w, 0, kW, kH, v).x0, -0.8 + 1e-9);
  v.reach = 0.05;
  const Stage r = run(w, v);
  EXPECT_TRUE(r.tris.empty());
  EXPECT_EQ(r.stats.clipped, 1);
  // Below and right of the frame alike.
  data_of(w).positions = {{0, -kH / 2.0f - 0.5f, -2}, {5, -kH / 2.0f - 0.5f, -2}, {0, -kH / 2.0f - 0.2f, -2}};
  v.reach = 0.6;
  EXPECT_EQ(run(w, v).tris.size(), 1u);
  v.reach = 0.1;
  EXPECT_TRUE(run(w, v).tris.empty());
  data_of(w).positions = {{kW / 2.0f + 0.3f, 0, -2}, {kW / 2.0f + 0.9f, 0, -2}, {kW / 2.0f + 0.3f, 5, -2}};
  v.reach = 0.4;
  EXPECT_EQ(run(w, v).tris.size(), 1u);
  v.reach = 0.2;
  EXPECT_TRUE(run(w, v).tris.empty());
}

}  // namespace
}  // namespace accumcl
