// The vertex stage against Mesa's own: OpenGL's feedback mode
// (glRenderMode(GL_FEEDBACK), GL_3D_COLOR) returns each primitive as the
// rasterizer would get it, after transformation, fixed-function lighting,
// clipping, culling and the viewport, in window coordinates. OSMesa
// (llvmpipe) draws the same triangles, one at a time, with the same pass
// set up the way a program of the accumulation-buffer era set it
// (accPerspective / accFrustum's window shift and eye translation,
// glLightfv under the view), and each of accumcl's ScreenTriangles must
// match what Mesa fed back: positions within Mesa's float rounding of the
// 1/256-px step, depth and colours within float error. Without OSMesa
// (libosmesa6-dev) the suite skips.
#include "accumcl/mesh_pipeline.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <random>
#include <vector>

#if ACCUMCL_HAVE_OSMESA
#include <GL/gl.h>
#include <GL/osmesa.h>
#endif

namespace accumcl {
namespace {

#if ACCUMCL_HAVE_OSMESA

constexpr int kW = 320, kH = 240;
constexpr int kWiden = 16;
constexpr double kPi = std::numbers::pi;

struct FeedbackVertex {
  double x, y, z;  // window, y down
  std::array<double, 4> color;
};
using Polygon = std::vector<FeedbackVertex>;

class MesaFeedback {
 public:
  MesaFeedback() : frame_(static_cast<std::size_t>(kW) * kH * 4) {
    ctx_ = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
    if (ctx_ && !OSMesaMakeCurrent(ctx_, frame_.data(), GL_UNSIGNED_BYTE, kW, kH)) {
      OSMesaDestroyContext(ctx_);
      ctx_ = nullptr;
    }
  }
  ~MesaFeedback() {
    if (ctx_) OSMesaDestroyContext(ctx_);
  }
  bool ok() const { return ctx_ != nullptr; }

  // The polygons Mesa feeds back for mesh 0 of `w` at pass `v`.
  std::vector<Polygon> draw(const World& w, const PassView& v) {
    std::vector<GLfloat> buffer(1 << 16);
    glFeedbackBuffer(static_cast<GLsizei>(buffer.size()), GL_3D_COLOR, buffer.data());
    glRenderMode(GL_FEEDBACK);
    // Feedback returns primitives clipped to the view volume, where
    // accumcl clips x and y only at its guard band and leaves the frame's
    // edges to the rasterizer: the volume and the viewport are widened
    // kWiden times about the frame's centre, which leaves every window
    // position where it was and moves Mesa's side planes far outside.
    glViewport(kW / 2 - kWiden * kW / 2, kH / 2 - kWiden * kH / 2, kWiden * kW, kWiden * kH);
    glDepthRange(0, 1);
    const Camera& cam = w.camera;
    // accPerspective / accFrustum (the Red Book's), written from their
    // published formulas: pixdx = -dx, pixdy = dy (our image's y is down).
    const double pixdx = -v.dx, pixdy = v.dy;
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    double eyedx = 0, eyedy = 0;
    if (cam.type == Projection::Perspective) {
      eyedx = v.lu * cam.aperture;
      eyedy = v.lv * cam.aperture;
      const double fov2 = cam.yfov * kPi / 180 / 2;
      const double top = cam.near / (std::cos(fov2) / std::sin(fov2));
      const double right = top * kW / kH;
      const double dx = -(pixdx * 2 * right / kW + eyedx * cam.near / cam.focus);
      const double dy = -(pixdy * 2 * top / kH + eyedy * cam.near / cam.focus);
      glFrustum(dx - kWiden * right, dx + kWiden * right, dy - kWiden * top, dy + kWiden * top, cam.near,
                cam.far);
    } else {
      const double dx = -(pixdx * 2 * cam.xmag / kW), dy = -(pixdy * 2 * cam.ymag / kH);
      glOrtho(dx - kWiden * cam.xmag, dx + kWiden * cam.xmag, dy - kWiden * cam.ymag, dy + kWiden * cam.ymag,
              cam.near, cam.far);
    }
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glTranslated(-eyedx, -eyedy, 0);
    glMultMatrixd(cam.view_at(v.time).m.data());

    const MeshObject& mesh = w.meshes[0];
    const Primitive& prim = mesh.primitives[0];
    const MeshData& d = *prim.data;
    auto f4 = [](const Vec3& c) { return std::array<GLfloat, 4>{GLfloat(c[0]), GLfloat(c[1]), GLfloat(c[2]), 1}; };
    for (int i = 0; i < 8; ++i) glDisable(GL_LIGHT0 + i);
    if (prim.lit) {
      glEnable(GL_LIGHTING);
      glEnable(GL_NORMALIZE);
      glLightModelfv(GL_LIGHT_MODEL_AMBIENT, f4(w.light_model.ambient).data());
      glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, w.light_model.local_viewer);
      glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, w.light_model.two_side);
      for (std::size_t i = 0; i < w.lights.size(); ++i) {
        const Light& l = w.lights[i];
        const GLenum id = GL_LIGHT0 + static_cast<GLenum>(i);
        const GLfloat pos[4] = {GLfloat(l.position[0]), GLfloat(l.position[1]), GLfloat(l.position[2]),
                                GLfloat(l.position[3])};
        const GLfloat dir[3] = {GLfloat(l.spot_direction[0]), GLfloat(l.spot_direction[1]),
                                GLfloat(l.spot_direction[2])};
        glLightfv(id, GL_POSITION, pos);  // under the view: world coordinates
        glLightfv(id, GL_SPOT_DIRECTION, dir);
        glLightfv(id, GL_AMBIENT, f4(l.ambient).data());
        glLightfv(id, GL_DIFFUSE, f4(l.diffuse).data());
        glLightfv(id, GL_SPECULAR, f4(l.specular).data());
        glLightf(id, GL_SPOT_EXPONENT, GLfloat(l.spot_exponent));
        glLightf(id, GL_SPOT_CUTOFF, GLfloat(l.spot_cutoff));
        glLightf(id, GL_CONSTANT_ATTENUATION, GLfloat(l.constant_attenuation));
        glLightf(id, GL_LINEAR_ATTENUATION, GLfloat(l.linear_attenuation));
        glLightf(id, GL_QUADRATIC_ATTENUATION, GLfloat(l.quadratic_attenuation));
        glEnable(id);
      }
      const Material& m = prim.material;
      glMaterialfv(GL_FRONT_AND_BACK, GL_AMBIENT, f4(m.ambient).data());
      glMaterialfv(GL_FRONT_AND_BACK, GL_DIFFUSE, f4(m.diffuse).data());
      glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, f4(m.specular).data());
      glMaterialfv(GL_FRONT_AND_BACK, GL_EMISSION, f4(m.emission).data());
      glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, GLfloat(m.shininess));
    } else {
      glDisable(GL_LIGHTING);
    }
    glShadeModel(mesh.shading == Shading::Flat ? GL_FLAT : GL_SMOOTH);
    glFrontFace(mesh.front_face == FrontFace::Ccw ? GL_CCW : GL_CW);
    if (mesh.cull == FaceCull::None) {
      glDisable(GL_CULL_FACE);
    } else {
      glEnable(GL_CULL_FACE);
      glCullFace(mesh.cull == FaceCull::Back ? GL_BACK : mesh.cull == FaceCull::Front ? GL_FRONT : GL_FRONT_AND_BACK);
    }
    glMultMatrixd(mesh.model_at(0, v.time, w.fps).m.data());
    glBegin(GL_TRIANGLES);
    for (const auto& t : d.triangles)
      for (const std::uint32_t i : t) {
        if (!d.normals.empty()) glNormal3fv(d.normals[i].data());
        std::array<float, 4> c = prim.color;
        if (!d.colors.empty())
          for (int k = 0; k < 4; ++k) c[k] *= d.colors[i][k];
        glColor4fv(c.data());
        glVertex3fv(d.positions[i].data());
      }
    glEnd();
    const GLint n = glRenderMode(GL_RENDER);
    std::vector<Polygon> out;
    for (GLint i = 0; i < n;) {
      const auto token = static_cast<GLint>(buffer[i++]);
      if (token != GL_POLYGON_TOKEN) {
        ADD_FAILURE() << "unexpected feedback token " << token;
        break;
      }
      const auto count = static_cast<int>(buffer[i++]);
      Polygon p;
      for (int k = 0; k < count; ++k, i += 7)
        p.push_back({buffer[i], kH - buffer[i + 1], buffer[i + 2],
                     {buffer[i + 3], buffer[i + 4], buffer[i + 5], buffer[i + 6]}});
      out.push_back(p);
    }
    return out;
  }

 private:
  OSMesaContext ctx_ = nullptr;
  std::vector<std::uint8_t> frame_;
};

// The largest differences seen between accumcl's vertices and Mesa's.
struct Differences {
  double position = 0;  // px, snapped against Mesa's unsnapped
  double depth = 0;
  double color = 0;
  int triangles = 0, polygons = 0;
};

// Whether a window point lies inside Mesa's widened view.
bool in_wide_view(double x, double y) {
  const double mx = (kWiden - 1) * kW / 2.0, my = (kWiden - 1) * kH / 2.0;
  return x > -mx && x < kW + mx && y > -my && y < kH + my;
}

// The same triangles on both sides (Mesa feeds a clipped polygon back as
// its fan of triangles, as accumcl draws it): as many, and each vertex of
// Mesa's within half a snapping step plus Mesa's float error (1/16 step) of
// one of ours and the other way round; depth and colour within float error
// (`color_tol`).
// Mesa's feedback leaves flat shading to the rasterizer (each vertex keeps
// its own colour): for a flat triangle, our colour on every corner is
// compared with Mesa's at the provoking (last) vertex; the corners of a
// clipped flat triangle are compared by position and depth only.
void compare(const std::vector<ScreenTriangle>& ours, const std::vector<Polygon>& mesa, Differences& diff,
             double color_tol, bool flat, const std::string& what) {
  std::size_t mesa_triangles = 0;
  for (const Polygon& p : mesa) mesa_triangles += p.size() - 2;
  ASSERT_EQ(ours.size(), mesa_triangles) << what;
  if (mesa.empty()) return;
  ++diff.polygons;
  diff.triangles += static_cast<int>(ours.size());
  const double tol = 0.5 / 256 + 1.0 / (16 * 256);
  for (const Polygon& p : mesa)
    for (const FeedbackVertex& m : p) {
      const ScreenVertex* best = nullptr;
      double best_d = 1e300;
      for (const auto& t : ours)
        for (const auto& v : t.v) {
          const double d = std::max(std::fabs(v.x / 256.0 - m.x), std::fabs(v.y / 256.0 - m.y));
          if (d < best_d) {
            best_d = d;
            best = &v;
          }
        }
      ASSERT_NE(best, nullptr);
      diff.position = std::max(diff.position, best_d);
      EXPECT_LE(best_d, tol) << what << ": Mesa's vertex (" << m.x << ", " << m.y << ") has none of ours";
      const double dz = std::fabs(best->z - m.z);
      diff.depth = std::max(diff.depth, dz);
      EXPECT_LE(dz, 1e-5) << what;
      if (flat) continue;
      for (int k = 0; k < 4; ++k) {
        const double dc = std::fabs(best->color[k] - m.color[k]);
        diff.color = std::max(diff.color, dc);
        EXPECT_LE(dc, color_tol) << what << ": channel " << k << " ours " << best->color[k] << " Mesa "
                                 << m.color[k];
      }
    }
  if (flat && ours.size() == 1 && mesa.size() == 1 && mesa[0].size() == 3) {
    const ScreenVertex& last = ours[0].v[2];
    const FeedbackVertex* provoking = &mesa[0][0];
    for (const FeedbackVertex& m : mesa[0])
      if (std::hypot(m.x - last.x / 256.0, m.y - last.y / 256.0) <
          std::hypot(provoking->x - last.x / 256.0, provoking->y - last.y / 256.0))
        provoking = &m;
    for (const auto& v : ours[0].v)
      for (int k = 0; k < 4; ++k) {
        const double dc = std::fabs(v.color[k] - provoking->color[k]);
        diff.color = std::max(diff.color, dc);
        EXPECT_LE(dc, color_tol) << what << " (flat): channel " << k;
      }
  }
  for (const auto& t : ours)
    for (const auto& v : t.v) {
      double best_d = 1e300;
      for (const Polygon& p : mesa)
        for (const FeedbackVertex& m : p)
          best_d = std::min(best_d, std::max(std::fabs(v.x / 256.0 - m.x), std::fabs(v.y / 256.0 - m.y)));
      EXPECT_LE(best_d, tol) << what << ": our vertex (" << v.x / 256.0 << ", " << v.y / 256.0
                             << ") has none of Mesa's";
    }
}

World random_world(std::mt19937& rng, bool lit, bool ortho) {
  std::uniform_real_distribution<double> u(-1, 1), p01(0, 1);
  World w;
  Camera& c = w.camera;
  c.type = ortho ? Projection::Orthographic : Projection::Perspective;
  c.yfov = 30 + 60 * p01(rng);
  c.near = 0.5 + p01(rng);
  c.far = 30;
  c.xmag = 3;
  c.ymag = 2.25;
  c.position = {u(rng), u(rng), 4 + u(rng)};
  c.target = {u(rng) * 0.5, u(rng) * 0.5, 0};
  c.aperture = ortho ? 0 : 0.3 * p01(rng);
  c.focus = 3 + 3 * p01(rng);
  w.light_model.ambient = {0.2 * p01(rng), 0.2 * p01(rng), 0.2 * p01(rng)};
  w.light_model.local_viewer = p01(rng) < 0.5;
  w.light_model.two_side = p01(rng) < 0.5;
  Light dir;  // directional
  dir.position = {u(rng), u(rng), 1, 0};
  dir.diffuse = {0.8, 0.7, 0.6};
  dir.specular = {0.9, 0.9, 0.9};
  Light point;  // positional, attenuated
  point.position = {2 * u(rng), 2 * u(rng), 2 + u(rng), 1};
  point.ambient = {0.05, 0.05, 0.05};
  point.diffuse = {0.3, 0.5, 0.7};
  point.linear_attenuation = 0.2;
  point.quadratic_attenuation = 0.05;
  Light spot;  // a positional spot
  spot.position = {0, 3, 3, 1};
  spot.spot_direction = {0, -1, -1};
  spot.spot_cutoff = 25;
  spot.spot_exponent = 8;
  spot.diffuse = {0.6, 0.6, 0.2};
  w.lights = {dir, point, spot};
  MeshObject m;
  m.name = "random";
  m.translation = {u(rng) * 0.3, u(rng) * 0.3, u(rng) * 0.3};
  m.rotation_axis = {u(rng), u(rng), u(rng) + 2};
  m.rotation_degrees = 180 * u(rng);
  m.scale = {1 + 0.5 * p01(rng), 1 + 0.5 * p01(rng), 1 + 0.5 * p01(rng)};
  m.motion.velocity = {0.05 * u(rng), 0, 0};
  m.motion.angular_velocity = 0.01;
  m.shading = p01(rng) < 0.3 ? Shading::Flat : Shading::Smooth;
  m.front_face = p01(rng) < 0.5 ? FrontFace::Ccw : FrontFace::Cw;
  m.cull = p01(rng) < 0.3 ? FaceCull::Back : FaceCull::None;
  Primitive prim;
  prim.lit = lit;
  prim.color = {float(p01(rng)), float(p01(rng)), float(p01(rng)), 1};
  prim.material.ambient = {0.2, 0.1, 0.1};
  prim.material.diffuse = {0.6, 0.5, 0.4};
  prim.material.specular = {0.5, 0.5, 0.5};
  prim.material.emission = {0.02, 0.0, 0.05};
  prim.material.shininess = 1 + 60 * p01(rng);
  auto d = std::make_shared<MeshData>();
  for (int k = 0; k < 3; ++k) {
    d->positions.push_back({float(1.5 * u(rng)), float(1.5 * u(rng)), float(1.5 * u(rng))});
    d->normals.push_back({float(u(rng)), float(u(rng)), float(u(rng))});
    d->colors.push_back({float(p01(rng)), float(p01(rng)), float(p01(rng)), 1});
  }
  d->triangles = {{0, 1, 2}};
  prim.data = d;
  m.primitives.push_back(prim);
  w.meshes.push_back(m);
  return w;
}

PassView random_pass(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  PassView v;
  v.time = 3 * u(rng);
  v.dx = 0.5 * u(rng);
  v.dy = 0.5 * u(rng);
  const double r = std::sqrt(std::fabs(u(rng))), a = kPi * u(rng);
  v.lu = r * std::cos(a);
  v.lv = r * std::sin(a);
  return v;
}

void run_random(bool lit, bool ortho, int cases, double color_tol) {
  MesaFeedback mesa;
  if (!mesa.ok()) GTEST_SKIP() << "no OSMesa context";
  std::mt19937 rng(lit * 2 + ortho + 7);
  Differences diff;
  int clipped = 0, skipped = 0, outside = 0;
  for (int i = 0; i < cases; ++i) {
    const World w = random_world(rng, lit, ortho);
    const PassView v = random_pass(rng);
    std::vector<ScreenTriangle> ours;
    PipelineStats stats;
    vertex_stage(w, kW, kH, v, ours, stats);
    const auto theirs = mesa.draw(w, v);
    // Beyond Mesa's widened view its side planes cut, where ours do not;
    // wholly outside ours (the triangle misses the view), Mesa's polygon
    // must miss the frame.
    bool wide = true;
    for (const auto& t : ours)
      for (const auto& q : t.v) wide = wide && in_wide_view(q.x / 256.0, q.y / 256.0);
    if (!wide) {
      ++skipped;
      continue;
    }
    if (stats.clipped == 1) {
      for (const Polygon& p : theirs) {
        double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
        for (const auto& q : p) {
          x0 = std::min(x0, q.x);
          x1 = std::max(x1, q.x);
          y0 = std::min(y0, q.y);
          y1 = std::max(y1, q.y);
        }
        EXPECT_TRUE(x1 <= 0 || x0 >= kW || y1 <= 0 || y0 >= kH) << "case " << i << ": dropped, but Mesa's reaches the frame";
      }
      ++outside;
      continue;
    }
    clipped += ours.size() > 1;
    compare(ours, theirs, diff, color_tol, w.meshes[0].shading == Shading::Flat, "case " + std::to_string(i));
    if (::testing::Test::HasFatalFailure()) return;
  }
  std::printf("%d cases (%d beyond Mesa's widened view, %d outside the view): %d drawn (%d clipped into "
              "several), %d triangles; largest differences: position %.3g px, depth %.3g, colour %.3g\n",
              cases, skipped, outside, diff.polygons, clipped, diff.triangles, diff.position, diff.depth,
              diff.color);
  EXPECT_GT(diff.polygons, cases / 3);
}

// A directional light with a spot cutoff: the GL specification applies the
// spot factor to every light, with P_pli V the direction away from the
// light.
TEST(MeshPipelineMesa, DirectionalSpotLight) {
  MesaFeedback mesa;
  if (!mesa.ok()) GTEST_SKIP() << "no OSMesa context";
  std::mt19937 rng(99);
  Differences diff;
  for (int i = 0; i < 40; ++i) {
    World w = random_world(rng, true, false);
    Light l;
    l.position = {0.2 * i / 40.0, 0.1, 1, 0};
    l.spot_direction = {0, 0, -1};
    l.spot_cutoff = 10 + i;
    l.spot_exponent = 3;
    l.ambient = {0.2, 0.2, 0.2};
    w.lights = {l};
    w.light_model.two_side = false;
    w.meshes[0].shading = Shading::Smooth;
    std::vector<ScreenTriangle> ours;
    PipelineStats stats;
    vertex_stage(w, kW, kH, {}, ours, stats);
    if (ours.size() != 1) continue;
    compare(ours, mesa.draw(w, {}), diff, 1e-4, false, "case " + std::to_string(i));
  }
  std::printf("directional spot: %d triangles, largest colour difference %.3g\n", diff.triangles, diff.color);
}

// A crumpled sheet: vertices shared by triangles facing either way, so a
// vertex may need its front colour, its back colour or both (two-sided
// lighting), each lit once. Every triangle is compared with Mesa's in
// submission order.
TEST(MeshPipelineMesa, CrumpledSheetSharedVertices) {
  MesaFeedback mesa;
  if (!mesa.ok()) GTEST_SKIP() << "no OSMesa context";
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const bool two_side : {false, true})
    for (const Shading shading : {Shading::Smooth, Shading::Flat}) {
      World w = random_world(rng, true, false);
      w.camera.position = {0, 0, 8};
      w.camera.target = {0, 0, 0};
      w.camera.near = 1;
      w.camera.yfov = 60;
      w.light_model.two_side = two_side;
      MeshObject& m = w.meshes[0];
      m.shading = shading;
      m.cull = FaceCull::None;
      m.scale = {1, 1, 1};
      auto d = std::make_shared<MeshData>();
      constexpr int kN = 9;
      for (int y = 0; y < kN; ++y)
        for (int x = 0; x < kN; ++x) {
          d->positions.push_back({float(x * 0.4 - 1.6 + 0.15 * u(rng)), float(y * 0.4 - 1.6 + 0.15 * u(rng)),
                                  float(0.8 * u(rng))});
          d->normals.push_back({float(0.5 * u(rng)), float(0.5 * u(rng)), 1});
        }
      for (std::uint32_t y = 0; y + 1 < kN; ++y)
        for (std::uint32_t x = 0; x + 1 < kN; ++x) {
          const std::uint32_t i = y * kN + x;
          d->triangles.push_back({i, i + 1, i + kN + 1});
          // Every other one wound the other way: back-facing.
          if ((x + y) % 2) d->triangles.push_back({i, i + kN, i + kN + 1});
          else d->triangles.push_back({i, i + kN + 1, i + kN});
        }
      m.primitives[0].data = d;
      std::vector<ScreenTriangle> ours;
      PipelineStats stats;
      const PassView v = random_pass(rng);
      vertex_stage(w, kW, kH, v, ours, stats);
      const auto theirs = mesa.draw(w, v);
      ASSERT_EQ(stats.drawn, static_cast<std::int64_t>(d->triangles.size() - stats.degenerate));
      ASSERT_EQ(ours.size(), theirs.size());
      double worst = 0;
      for (std::size_t t = 0; t < ours.size(); ++t) {
        ASSERT_EQ(theirs[t].size(), 3u);
        const auto& fb = theirs[t];
        for (int k = 0; k < 3; ++k) {
          // Our corner k at Mesa's corner nearest it; flat: Mesa's last.
          const ScreenVertex& o = ours[t].v[k];
          int near_k = 0;
          for (int j = 1; j < 3; ++j)
            if (std::hypot(fb[j].x - o.x / 256.0, fb[j].y - o.y / 256.0) <
                std::hypot(fb[near_k].x - o.x / 256.0, fb[near_k].y - o.y / 256.0))
              near_k = j;
          EXPECT_LE(std::hypot(fb[near_k].x - o.x / 256.0, fb[near_k].y - o.y / 256.0), 0.003);
          int ref = near_k;
          if (shading == Shading::Flat) {
            ref = 0;  // Mesa's vertex at our last corner
            const ScreenVertex& last = ours[t].v[2];
            for (int j = 1; j < 3; ++j)
              if (std::hypot(fb[j].x - last.x / 256.0, fb[j].y - last.y / 256.0) <
                  std::hypot(fb[ref].x - last.x / 256.0, fb[ref].y - last.y / 256.0))
                ref = j;
          }
          for (int c = 0; c < 4; ++c) {
            worst = std::max(worst, std::fabs(o.color[c] - fb[ref].color[c]));
            EXPECT_LE(std::fabs(o.color[c] - fb[ref].color[c]), 1e-4) << "triangle " << t << " corner " << k;
          }
        }
      }
      std::printf("sheet (two_side %d, flat %d): %zu triangles, largest colour difference %.3g\n", two_side,
                  shading == Shading::Flat, ours.size(), worst);
    }
}

// A sliver that snapping turns over: counter-clockwise as given (in
// 1/256-px steps, A (1024, 2688), B (5024, 2688.6), C (3024, 2688.4): C lies
// 0.1 step above AB), clockwise once B and C are snapped, with eight pixel
// centres on its snapped bottom edge (row 10). llvmpipe draws it as the
// back face it has become; so must the vertex stage keep it, or cull it.
TEST(MeshPipelineMesa, TurnedOverSliverIsFacedAsSnapped) {
  constexpr int kS = 64;
  std::vector<std::uint8_t> frame(kS * kS * 4);
  OSMesaContext ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
  if (!ctx || !OSMesaMakeCurrent(ctx, frame.data(), GL_UNSIGNED_BYTE, kS, kS)) {
    if (ctx) OSMesaDestroyContext(ctx);
    GTEST_SKIP() << "no OSMesa context";
  }
  const double s = 1.0 / 256;
  const double p[3][2] = {{1024 * s, 2688 * s}, {5024 * s, 2688.6 * s}, {3024 * s, 2688.4 * s}};
  // Ours: an orthographic camera of one unit per pixel with the window's
  // origin at the bottom-left corner, as glOrtho(0, 64, 0, 64) (GL's y up).
  World w;
  w.camera.type = Projection::Orthographic;
  w.camera.xmag = kS / 2.0;
  w.camera.ymag = kS / 2.0;
  w.camera.near = 0.5;
  w.camera.far = 2;
  auto d = std::make_shared<MeshData>();
  for (const auto& q : p) d->positions.push_back({float(q[0] - kS / 2.0), float(q[1] - kS / 2.0), -1});
  d->triangles = {{0, 1, 2}};
  MeshObject m;
  Primitive prim;
  prim.data = d;
  m.primitives.push_back(prim);
  w.meshes.push_back(m);
  for (const FaceCull cull : {FaceCull::None, FaceCull::Back, FaceCull::Front}) {
    std::fill(frame.begin(), frame.end(), 0);
    glViewport(0, 0, kS, kS);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glOrtho(0, kS, 0, kS, -1, 1);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glClearColor(0, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    if (cull == FaceCull::None) {
      glDisable(GL_CULL_FACE);
    } else {
      glEnable(GL_CULL_FACE);
      glCullFace(cull == FaceCull::Back ? GL_BACK : GL_FRONT);
    }
    glColor3f(1, 1, 1);
    glBegin(GL_TRIANGLES);
    for (const auto& q : p) glVertex2d(q[0], q[1]);
    glEnd();
    glFinish();
    int lit = 0;
    for (int i = 0; i < kS * kS; ++i) lit += frame[i * 4] > 0;
    w.meshes[0].cull = cull;
    std::vector<ScreenTriangle> ours;
    PipelineStats stats;
    vertex_stage(w, kS, kS, {}, ours, stats);
    EXPECT_EQ(!ours.empty(), lit > 0) << "cull " << static_cast<int>(cull) << ": Mesa drew " << lit << " pixels";
    EXPECT_EQ(lit, cull == FaceCull::Back ? 0 : 8);  // the premise: the sliver covers 8 pixel centres
  }
  OSMesaDestroyContext(ctx);
}

// Snapping at exact halves of a step, against llvmpipe's coverage: a
// rectangle's left edge at x = 2688.5 steps (10.5 px + 1/512) covers pixel
// column 10 (centre 2688) exactly when it snaps to 2688 (a sample on a left
// edge is inside); half to even gives 2688, half up 2689.
TEST(MeshPipelineMesa, SnappingTiesAsLlvmpipe) {
  constexpr int kS = 64;
  std::vector<std::uint8_t> frame(kS * kS * 4);
  OSMesaContext ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
  if (!ctx || !OSMesaMakeCurrent(ctx, frame.data(), GL_UNSIGNED_BYTE, kS, kS)) {
    if (ctx) OSMesaDestroyContext(ctx);
    GTEST_SKIP() << "no OSMesa context";
  }
  World w;
  w.camera.type = Projection::Orthographic;
  w.camera.xmag = kS / 2.0;
  w.camera.ymag = kS / 2.0;
  w.camera.near = 0.5;
  w.camera.far = 2;
  MeshObject m;
  m.primitives.emplace_back();
  w.meshes.push_back(m);
  for (const double steps : {2687.5, 2688.5, 2689.5, 2688.25, 2688.75}) {
    const double x = steps / 256;
    glViewport(0, 0, kS, kS);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glOrtho(0, kS, 0, kS, -1, 1);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glDisable(GL_CULL_FACE);
    glClearColor(0, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glColor3f(1, 1, 1);
    glBegin(GL_TRIANGLES);
    glVertex2d(x, 2);
    glVertex2d(40, 2);
    glVertex2d(x, 30);
    glEnd();
    glFinish();
    bool drawn = false;
    for (int y = 0; y < kS; ++y) drawn |= frame[(y * kS + 10) * 4] > 0;
    auto d = std::make_shared<MeshData>();
    d->positions = {{float(x - kS / 2.0), 2 - kS / 2.0f, -1}, {40 - kS / 2.0f, 2 - kS / 2.0f, -1},
                    {float(x - kS / 2.0), 30 - kS / 2.0f, -1}};
    d->triangles = {{0, 1, 2}};
    w.meshes[0].primitives[0].data = d;
    std::vector<ScreenTriangle> ours;
    PipelineStats stats;
    vertex_stage(w, kS, kS, {}, ours, stats);
    ASSERT_EQ(ours.size(), 1u);
    EXPECT_EQ(ours[0].v[0].x <= 2688, drawn) << "edge at " << steps << " steps: ours snapped to " << ours[0].v[0].x;
  }
  OSMesaDestroyContext(ctx);
}

TEST(MeshPipelineMesa, UnlitPerspectiveFeedbackMatches) { run_random(false, false, 300, 2e-6); }
TEST(MeshPipelineMesa, UnlitOrthographicFeedbackMatches) { run_random(false, true, 300, 2e-6); }
TEST(MeshPipelineMesa, LitPerspectiveFeedbackMatches) { run_random(true, false, 300, 1e-4); }
TEST(MeshPipelineMesa, LitOrthographicFeedbackMatches) { run_random(true, true, 300, 1e-4); }

#else

TEST(MeshPipelineMesa, SkippedWithoutOSMesa) { GTEST_SKIP() << "OSMesa not installed (libosmesa6-dev)"; }

#endif

}  // namespace
}  // namespace accumcl
