// 3D scenes against Mesa's glAccum (docs/render.md, "What matches Mesa"):
// the same World drawn by accumcl's Renderer (--color unorm8 --accum
// snorm16, one spatial sample at the pixel centre) and by llvmpipe through
// OSMesa as an accumulation-buffer program drew it (tests/mesa_world.cpp,
// independent of accumcl's vertex stage). First the oracle itself is held
// against a brute-force coverage computed here from GL's rules (pixel
// centres at +1/2, vertices snapped to 1/256 px, samples on left and bottom
// edges inside). Without OSMesa the suite skips.
#include "accumcl/accum_buffer.hpp"
#include "accumcl/error.hpp"
#include "accumcl/filter.hpp"
#include "accumcl/renderer.hpp"
#include "accumcl/scene.hpp"
#include "device_fixture.hpp"
#include "mesa_scenes.hpp"
#include "mesa_world.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <iostream>
#include <limits>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace accumcl {
namespace {

using testing::MesaFrame;
using testing::MesaPass;

#define REQUIRE_MESA()                                               \
  do {                                                               \
    std::string why_;                                                \
    if (!testing::mesa_available(&why_)) GTEST_SKIP() << why_;       \
  } while (0)

// ---------------------------------------------------------------------------
// Brute force: a flat triangle's coverage from GL's rules, exact integers.

struct FlatTri {
  std::array<std::array<double, 2>, 3> p;  // image pixels, x right, y down
  double depth;                            // eye distance
  std::array<std::uint8_t, 3> rgb;
};

// 1/256 px fixed point, rounded to nearest (llvmpipe's snapping).
std::int64_t snap(double v) { return std::llround(v * 256.0); }

// The sample (sx, sy) (1/256 px, GL window coordinates, y up) inside the
// triangle (GL coordinates, 1/256 px): edge functions of the
// counter-clockwise ordering, a sample on an edge inside only when the edge
// is a left edge (going down) or a bottom edge (horizontal, going right).
bool covers(std::array<std::array<std::int64_t, 2>, 3> v, std::int64_t sx, std::int64_t sy) {
  const std::int64_t area = (v[1][0] - v[0][0]) * (v[2][1] - v[0][1]) - (v[1][1] - v[0][1]) * (v[2][0] - v[0][0]);
  if (area == 0) return false;
  if (area < 0) std::swap(v[1], v[2]);
  for (int e = 0; e < 3; ++e) {
    const auto& a = v[static_cast<std::size_t>(e)];
    const auto& b = v[static_cast<std::size_t>((e + 1) % 3)];
    const std::int64_t dx = b[0] - a[0], dy = b[1] - a[1];
    const std::int64_t E = dx * (sy - a[1]) - dy * (sx - a[0]);
    if (E < 0) return false;
    if (E == 0 && !(dy < 0 || (dy == 0 && dx > 0))) return false;
  }
  return true;
}

// The frame that flat unlit triangles give under GL_LESS, sampled at the
// pixel centres moved by (dx, dy) px (right, down): brute force.
MesaFrame brute_force(const std::vector<FlatTri>& tris, int w, int h, std::array<std::uint8_t, 3> bg, double dx,
                      double dy) {
  MesaFrame f;
  f.width = w;
  f.height = h;
  f.rgb.resize(static_cast<std::size_t>(w) * h * 3);
  std::vector<std::array<std::array<std::int64_t, 2>, 3>> gl;
  for (const FlatTri& t : tris) {
    std::array<std::array<std::int64_t, 2>, 3> v{};
    // The jitter moves the geometry by (-dx, +dy) in GL window coordinates
    // before snapping, as the shifted projection window does.
    for (int k = 0; k < 3; ++k)
      v[static_cast<std::size_t>(k)] = {snap(t.p[static_cast<std::size_t>(k)][0] - dx),
                                        snap(h - t.p[static_cast<std::size_t>(k)][1] + dy)};
    gl.push_back(v);
  }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const std::int64_t sx = x * 256 + 128, sy = (h - 1 - y) * 256 + 128;
      double best = std::numeric_limits<double>::infinity();
      std::array<std::uint8_t, 3> c = bg;
      for (std::size_t i = 0; i < tris.size(); ++i)
        if (covers(gl[i], sx, sy) && tris[i].depth < best) {
          best = tris[i].depth;
          c = tris[i].rgb;
        }
      for (int k = 0; k < 3; ++k) f.rgb[(static_cast<std::size_t>(y) * w + x) * 3 + k] = c[static_cast<std::size_t>(k)];
    }
  return f;
}

std::shared_ptr<MeshData> one_triangle(int w, int h, const FlatTri& t) {
  auto d = std::make_shared<MeshData>();
  for (const auto& p : t.p) d->positions.push_back(testing::pixel_point(w, h, p[0], p[1], t.depth));
  d->triangles.push_back({0, 1, 2});
  return d;
}

World flat_world(const std::vector<FlatTri>& tris, int w, int h) {
  World world = testing::pixel_ortho_world(w, h);
  for (const FlatTri& t : tris)
    world.meshes.push_back(testing::unlit_mesh(one_triangle(w, h, t),
                                               {t.rgb[0] / 255.0f, t.rgb[1] / 255.0f, t.rgb[2] / 255.0f, 1.0f}));
  return world;
}

// Random triangles with vertices on the 1/64 px grid inside the frame
// (`inset` px from its edges: llvmpipe clips what crosses them, and the
// clipped polygon's new vertices snap off the grid), at distinct depths, in
// distinct colours; and axis-aligned ones with edges through sample points
// (pixel centres).
std::vector<FlatTri> grid_triangles(std::mt19937& rng, int w, int h, int n, int inset = 0) {
  std::uniform_int_distribution<int> gx(inset * 64, (w - inset) * 64), gy(inset * 64, (h - inset) * 64);
  std::uniform_int_distribution<int> byte(1, 255);
  std::vector<FlatTri> tris;
  for (int i = 0; i < n; ++i) {
    FlatTri t{};
    if (i % 4 == 3) {
      // Right triangle, legs on pixel-centre lines: samples exactly on edges.
      const double x0 = std::uniform_int_distribution<int>(inset, w - 1 - inset)(rng) + 0.5;
      const double y0 = std::uniform_int_distribution<int>(inset, h - 1 - inset)(rng) + 0.5;
      const int turn = static_cast<int>(rng() % 4);
      const double sx = (turn & 1) ? -1 : 1, sy = (turn & 2) ? -1 : 1;
      // Legs of 2 to 20 px that stay inside the frame.
      const int amax = static_cast<int>(std::floor(sx > 0 ? w - inset - x0 : x0 - inset));
      const int bmax = static_cast<int>(std::floor(sy > 0 ? h - inset - y0 : y0 - inset));
      if (amax < 2 || bmax < 2) {
        --i;
        continue;
      }
      const double a = std::uniform_int_distribution<int>(2, std::min(20, amax))(rng);
      const double b = std::uniform_int_distribution<int>(2, std::min(20, bmax))(rng);
      t.p = {{{x0, y0}, {x0 + sx * a, y0}, {x0, y0 + sy * b}}};
    } else {
      for (auto& p : t.p) p = {gx(rng) / 64.0, gy(rng) / 64.0};
    }
    t.depth = 2.0 + i * 0.5;  // distinct, in front of far = 65
    t.rgb = {static_cast<std::uint8_t>(byte(rng)), static_cast<std::uint8_t>(byte(rng)),
             static_cast<std::uint8_t>(byte(rng))};
    tris.push_back(t);
  }
  std::shuffle(tris.begin(), tris.end(), rng);  // submission order unrelated to depth
  return tris;
}

int count_differences(const MesaFrame& a, const MesaFrame& b, std::string* first = nullptr) {
  int n = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      bool d = false;
      for (int c = 0; c < 3; ++c) d |= a.at(x, y, c) != b.at(x, y, c);
      if (d && n++ == 0 && first) {
        std::ostringstream s;
        s << "(" << x << "," << y << "): " << int(a.at(x, y, 0)) << "," << int(a.at(x, y, 1)) << ","
          << int(a.at(x, y, 2)) << " vs " << int(b.at(x, y, 0)) << "," << int(b.at(x, y, 1)) << ","
          << int(b.at(x, y, 2));
        *first = s.str();
      }
    }
  return n;
}

// ---------------------------------------------------------------------------
// The oracle against the brute force.

TEST(MesaWorld, FlatTrianglesOnTheGridMatchBruteForceCoverage) {
  REQUIRE_MESA();
  const int w = 64, h = 64;
  std::mt19937 rng(2401);
  int pixels_covered = 0;
  for (int scene = 0; scene < 6; ++scene) {
    const std::vector<FlatTri> tris = grid_triangles(rng, w, h, 16);
    const World world = flat_world(tris, w, h);
    for (const auto& jitter : std::vector<std::array<double, 2>>{{0, 0}, {0.25, -0.375}, {-17 / 64.0, 5 / 64.0}}) {
      SCOPED_TRACE("scene " + std::to_string(scene) + " jitter " + std::to_string(jitter[0]) + "," +
                   std::to_string(jitter[1]));
      MesaPass pass;
      pass.dx = jitter[0];
      pass.dy = jitter[1];
      const MesaFrame mesa = testing::mesa_draw_pass(world, w, h, {0, 0, 0}, pass);
      const MesaFrame want = brute_force(tris, w, h, {0, 0, 0}, jitter[0], jitter[1]);
      std::string first;
      EXPECT_EQ(count_differences(mesa, want, &first), 0) << "first: Mesa vs brute force at " << first;
      for (std::size_t i = 0; i < want.rgb.size(); i += 3) pixels_covered += want.rgb[i] != 0;
    }
  }
  EXPECT_GT(pixels_covered, 6 * 3 * 64 * 64 / 4);  // the scenes draw something
}

TEST(MesaWorld, SnapsVerticesToTheNearest256thOfAPixel) {
  // A vertical edge at x = 10.5 + e: e = 1/1024 snaps back onto the sample
  // column's centre (a left edge through it: inside), e = 1/256 moves past
  // it (outside), e = -1/1024 snaps back (inside), e = -1/256 (inside, well
  // left of it).
  REQUIRE_MESA();
  const int w = 32, h = 16;
  for (double e : {1 / 1024.0, 1 / 256.0, -1 / 1024.0, -1 / 256.0, 3 / 512.0 + 1 / 2048.0}) {
    const FlatTri t{{{{10.5 + e, 2.0}, {10.5 + e, 12.0}, {20.0, 7.0}}}, 3.0, {200, 100, 50}};
    const MesaFrame mesa = testing::mesa_draw_pass(flat_world({t}, w, h), w, h, {0, 0, 0}, MesaPass{});
    const MesaFrame want = brute_force({t}, w, h, {0, 0, 0}, 0, 0);
    std::string first;
    EXPECT_EQ(count_differences(mesa, want, &first), 0) << "e = " << e << ": " << first;
    const bool column_in = want.at(10, 7, 0) != 0;
    EXPECT_EQ(column_in, snap(10.5 + e) <= snap(10.5)) << "e = " << e;
  }
}

TEST(MesaWorld, AccumulatesPassesAsGlAccumWould) {
  // Two passes of weight 1/2 over a triangle moving one pixel: where both
  // cover, the colour; where one, glAccum's half of it (snorm16: 200 ->
  // round(200/255 * 32767) * 1/2 ... back to 8 bits is 100).
  REQUIRE_MESA();
  const int w = 16, h = 16;
  World world = flat_world({FlatTri{{{{2.0, 2.0}, {10.0, 2.0}, {2.0, 10.0}}}, 3.0, {200, 200, 200}}}, w, h);
  world.meshes[0].motion.velocity = {1, 0, 0};  // one scene unit (pixel) per frame, right
  const MesaFrame f = testing::mesa_render(world, w, h, {0, 0, 0}, {{0, 0.5}, {1, 0.5}});
  EXPECT_EQ(f.at(3, 3, 0), 200);  // covered in both passes
  EXPECT_EQ(f.at(2, 3, 0), 100);  // only at t = 0
  EXPECT_EQ(f.at(0, 3, 0), 0);
}

// The oracle's jitter and lens against the contract, derived here: a camera
// with yfov 90 on a 64 x 64 frame maps eye-space (X, Y, -d) to image
// x = (X/d + 1) 32, y = (1 - Y/d) 32.
World quad_world(double d, double x_left, double y_top, double aperture = 0, double focus = 1) {
  World w;
  w.camera.type = Projection::Perspective;
  w.camera.yfov = 90;
  w.camera.near = 1;
  w.camera.far = 100;
  w.camera.aperture = aperture;
  w.camera.focus = focus;
  // The quad's left edge at image x = x_left, its top edge at image y = y_top,
  // reaching well past the frame's right and bottom edges.
  const float X0 = static_cast<float>(d * (x_left / 32.0 - 1)), Y0 = static_cast<float>(d * (1 - y_top / 32.0));
  auto q = std::make_shared<MeshData>();
  const float z = static_cast<float>(-d), far_x = static_cast<float>(3 * d), low_y = static_cast<float>(-3 * d);
  q->positions = {{X0, low_y, z}, {far_x, low_y, z}, {far_x, Y0, z}, {X0, Y0, z}};
  q->triangles = {{0, 1, 2}, {0, 2, 3}};
  w.meshes.push_back(testing::unlit_mesh(q, {1, 1, 1, 1}));
  return w;
}

bool lit_at(const MesaFrame& f, int x, int y) { return f.at(x, y, 0) == 255; }

TEST(MesaWorld, SubpixelOffsetMovesTheSamplePointRightAndDown) {
  // Left edge at x = 20.6, top edge at y = 15.6: pixel (20, 30)'s centre is
  // 0.1 px left of the edge, (40, 15)'s 0.1 px above the top. dx = +1/4
  // moves the sample to 20.75 (inside), dy = +1/4 to 15.75 (inside).
  REQUIRE_MESA();
  const World w = quad_world(4, 20.6, 15.6);
  auto draw = [&](double dx, double dy) {
    MesaPass p;
    p.dx = dx;
    p.dy = dy;
    return testing::mesa_draw_pass(w, 64, 64, {0, 0, 0}, p);
  };
  const MesaFrame still = draw(0, 0), right = draw(0.25, 0), left = draw(-0.25, 0), down = draw(0, 0.25),
                  up = draw(0, -0.25);
  EXPECT_FALSE(lit_at(still, 20, 30));
  EXPECT_TRUE(lit_at(still, 21, 30));
  EXPECT_TRUE(lit_at(right, 20, 30));
  EXPECT_FALSE(lit_at(left, 20, 30));
  EXPECT_FALSE(lit_at(still, 40, 15));
  EXPECT_TRUE(lit_at(still, 40, 16));
  EXPECT_TRUE(lit_at(down, 40, 15));
  EXPECT_FALSE(lit_at(up, 40, 15));
}

TEST(MesaWorld, LensOffsetKeepsTheFocusPlaneAndShiftsTheRest) {
  // Aperture 1/2, focus 4: the eye moves by lu/2; a point at distance d
  // moves by (lu/2)(1/4 - 1/d) near-plane units, 32 px each: 0 at d = 4,
  // +2 px at d = 8 for lu = 1 (farther than the focus: with the eye).
  REQUIRE_MESA();
  for (double lu : {1.0, -1.0}) {
    SCOPED_TRACE("lu " + std::to_string(lu));
    MesaPass p;
    p.lu = lu;
    const MesaFrame in_focus = testing::mesa_draw_pass(quad_world(4, 20.6, 15.6, 0.5, 4), 64, 64, {0, 0, 0}, p);
    EXPECT_FALSE(lit_at(in_focus, 20, 30));
    EXPECT_TRUE(lit_at(in_focus, 21, 30));
    const MesaFrame far = testing::mesa_draw_pass(quad_world(8, 20.6, 15.6, 0.5, 4), 64, 64, {0, 0, 0}, p);
    // The edge at 20.6 + 2 lu.
    const double edge = 20.6 + 2 * lu;
    for (int x = 16; x < 26; ++x) EXPECT_EQ(lit_at(far, x, 30), x + 0.5 > edge) << "x " << x;
    // lv: vertical, the same way (up on the lens disk: the eye moves up,
    // the far edge moves up in the image).
    MesaPass v;
    v.lv = lu;
    const MesaFrame farv = testing::mesa_draw_pass(quad_world(8, 20.6, 15.6, 0.5, 4), 64, 64, {0, 0, 0}, v);
    const double top = 15.6 - 2 * lu;
    for (int y = 11; y < 21; ++y) EXPECT_EQ(lit_at(farv, 40, y), y + 0.5 > top) << "y " << y;
  }
}

// ---------------------------------------------------------------------------
// accumcl against Mesa.

struct Rendered {
  Image image;                  // accumcl's frame
  std::vector<MesaPass> passes;  // the passes it drew
  int channels = 3;
};

RenderOptions mesa_options(const char* temporal, int n, PointSet points = PointSet::Grid) {
  RenderOptions o;
  o.filter = parse_filter(temporal);
  o.schedule.samples = n;
  o.schedule.points = points;
  o.schedule.weighting = Weighting::Weighted;
  o.schedule.spatial = parse_filter("box:width=1");
  o.spatial_samples = 1;
  o.accum = AccumConfig{0, 0, 0, ColorFormat::Unorm8, AccumFormat::Snorm16, Overflow::Wrap};
  return o;
}

Scene scene_of(const World& world, int w, int h, std::array<float, 3> bg = {0, 0, 0}) {
  Scene s;
  s.width = w;
  s.height = h;
  s.first_frame = 0;
  s.last_frame = 0;
  s.background = bg;
  s.channels = 3;
  s.world = std::make_shared<World>(world);
  return s;
}

// accumcl's frame `frame` and the passes its schedule drew, as MesaPasses
// (t absolute). nullopt, with the reason, where the renderer refuses 3D
// scenes.
std::optional<Rendered> render_accumcl(const Scene& scene, const RenderOptions& o, std::int64_t frame,
                                       std::string* why) {
  try {
    Renderer r(testing::shared_device(), scene, o);
    if (r.rasterizer() != nullptr) {
      // The 2D scenes' rasterizer: this build has no triangle pipeline
      // behind the Renderer, and would draw the background alone.
      *why = "the Renderer draws 3D scenes with the 2D rasterizer (no triangle pipeline in this build)";
      return std::nullopt;
    }
    Rendered out;
    const Schedule s = r.schedule(frame);
    for (const Pass& p : s.passes)
      out.passes.push_back({static_cast<double>(frame) + p.t, p.weight, p.dx, p.dy, p.lu, p.lv});
    out.image = r.render(frame);
    out.channels = out.image.channels;
    return out;
  } catch (const InputError& e) {
    *why = e.what();
    return std::nullopt;
  }
}

struct Agreement {
  std::int64_t pixels = 0;
  std::int64_t identical = 0;
  std::int64_t within_one = 0;  // every channel within one 8-bit level
  int max_diff = 0;             // 8-bit levels, any channel
  std::string worst;            // where max_diff is
  double identical_pct() const { return 100.0 * identical / pixels; }
  double within_one_pct() const { return 100.0 * within_one / pixels; }
};

Agreement compare(const MesaFrame& mesa, const Image& got) {
  Agreement a;
  for (int y = 0; y < mesa.height; ++y)
    for (int x = 0; x < mesa.width; ++x) {
      int d = 0;
      for (int c = 0; c < 3; ++c) {
        const int ch = got.channels == 1 ? 0 : c;
        const int g = unorm8_from_float(got.at(x, y, ch));
        d = std::max(d, std::abs(g - int(mesa.at(x, y, c))));
      }
      ++a.pixels;
      a.identical += d == 0;
      a.within_one += d <= 1;
      if (d > a.max_diff) {
        a.max_diff = d;
        std::ostringstream s;
        s << "(" << x << "," << y << ") Mesa " << int(mesa.at(x, y, 0)) << "," << int(mesa.at(x, y, 1)) << ","
          << int(mesa.at(x, y, 2)) << " accumcl";
        for (int c = 0; c < 3; ++c) s << (c ? "," : " ") << int(unorm8_from_float(got.at(x, y, got.channels == 1 ? 0 : c)));
        a.worst = s.str();
      }
    }
  return a;
}

// The largest difference one pass can make: its weight times a full 8-bit
// swing, plus one level for the final RETURN's rounding.
int one_pass_share(const std::vector<MesaPass>& passes) {
  double w = 0;
  for (const MesaPass& p : passes) w = std::max(w, std::fabs(p.weight));
  return static_cast<int>(std::ceil(w * 255.0)) + 1;
}

void report(const std::string& name, const Agreement& a, int share) {
  std::cout << "[mesa-3d] " << name << ": " << std::fixed << std::setprecision(3) << a.identical_pct()
            << " % identical, " << a.within_one_pct() << " % within 1 level, max diff " << a.max_diff
            << " levels (one pass's share " << share << ")" << (a.worst.empty() ? "" : " at " + a.worst) << "\n";
  ::testing::Test::RecordProperty(name + "_identical_pct", std::to_string(a.identical_pct()));
  ::testing::Test::RecordProperty(name + "_within1_pct", std::to_string(a.within_one_pct()));
  ::testing::Test::RecordProperty(name + "_max_diff", a.max_diff);
}

#define RENDER_OR_SKIP(var, scene, options, frame)                               \
  std::string why_render_;                                                       \
  const std::optional<Rendered> var = render_accumcl(scene, options, frame, &why_render_); \
  if (!var) GTEST_SKIP() << "accumcl does not render this 3D scene: " << why_render_

TEST(MesaVsAccumcl, ExactCaseIsBitIdentical) {
  // Orthographic camera, one scene unit per pixel, vertices, motion and
  // jitters on the 1/64 px grid (velocity 2 px/frame at the times
  // (i + 1/2)/8 - 1/2: offsets on a 1/8 px grid; sub-pixel offsets k/64 from
  // a table, as --schedule FILE gives them), a power-of-two frame, unlit
  // overlapping triangles at distinct depths, all 2 px inside the frame
  // (clear of llvmpipe's clipping): every pass's coverage and depth test is
  // exact on both sides, so Mesa's glAccum frame bit for bit.
  REQUIRE_MESA();
  const int w = 64, h = 64;
  std::mt19937 rng(77);
  World world = flat_world(grid_triangles(rng, w, h, 20, /*inset=*/2), w, h);
  world.meshes[3].motion.velocity = {2, 0, 0};
  world.meshes[7].motion.velocity = {0, -2, 0};
  const Scene scene = scene_of(world, w, h, {51 / 255.0f, 102 / 255.0f, 153 / 255.0f});
  auto table = std::make_shared<std::vector<Pass>>();
  std::uniform_int_distribution<int> jitter(-31, 31);
  for (int i = 0; i < 8; ++i) {
    Pass p;
    p.t = (i + 0.5) / 8 - 0.5;
    p.weight = 1.0 / 8;
    p.dx = jitter(rng) / 64.0;
    p.dy = jitter(rng) / 64.0;
    table->push_back(p);
  }
  RenderOptions o = mesa_options("box:width=1", 8);
  o.schedule.table = table;
  RENDER_OR_SKIP(got, scene, o, 0);
  const MesaFrame mesa = testing::mesa_render(world, w, h, scene.background, got->passes);
  const Agreement a = compare(mesa, got->image);
  report("exact", a, one_pass_share(got->passes));
  EXPECT_EQ(a.identical, a.pixels) << "max diff " << a.max_diff << " at " << a.worst;
  // The table's jitters reached both sides: without them Mesa's frame differs.
  std::vector<MesaPass> unjittered = got->passes;
  for (MesaPass& p : unjittered) p.dx = p.dy = 0;
  EXPECT_LT(compare(testing::mesa_render(world, w, h, scene.background, unjittered), got->image).identical, a.pixels);
}

// A perspective world: the camera at (0, 0.3, 2.5) looking at the origin,
// the given meshes.
World perspective_world(double yfov = 40) {
  World w;
  w.camera.type = Projection::Perspective;
  w.camera.yfov = yfov;
  w.camera.near = 0.5;
  w.camera.far = 20;
  w.camera.position = {0, 0.3, 2.5};
  w.camera.target = {0, 0, 0};
  w.camera.up = {0, 1, 0};
  return w;
}

// A colour of whole 8-bit levels (k / 255): perspective-correct
// interpolation of a constant colour is not exact in llvmpipe's float
// arithmetic, so a colour halfway between two levels (0.9 * 255 = 229.5)
// comes out on either side of the tie; whole levels stay put.
std::array<float, 4> byte_colour(int r, int g, int b) { return {r / 255.0f, g / 255.0f, b / 255.0f, 1.0f}; }
constexpr std::array<float, 3> kMovingBackground{13 / 255.0f, 13 / 255.0f, 26 / 255.0f};

// Unlit solids under perspective, rotated, scaled, moving and spinning; the
// camera moves too. `gradient`: the sphere's colour interpolated from its
// vertices' (Gouraud), else every mesh in one colour of whole 8-bit levels.
World moving_world(bool gradient) {
  World world = perspective_world();
  auto sphere = testing::uv_sphere(0.5, 12, 24);
  auto box = testing::cube(0.35);
  auto coloured = std::make_shared<MeshData>(*sphere);
  if (gradient)
    for (const auto& p : coloured->positions) coloured->colors.push_back({0.5f + p[0], 0.5f + p[1], 0.5f + p[2], 1});
  MeshObject a = testing::unlit_mesh(coloured, gradient ? std::array<float, 4>{1, 1, 1, 1}
                                                        : byte_colour(204, 77, 128), "sphere");
  a.translation = {-0.6, 0, -0.5};
  a.motion.velocity = {0.3, 0, 0};
  MeshObject b = testing::unlit_mesh(box, byte_colour(230, 153, 26), "box");
  b.translation = {0.6, 0.1, 0};
  b.rotation_axis = {1, 1, 0};
  b.rotation_degrees = 30;
  b.scale = {1, 1.5, 1};
  b.motion.angular_velocity = 0.05;
  b.motion.axis = {0, 1, 0};
  b.cull = FaceCull::Back;
  MeshObject c = testing::unlit_mesh(testing::torus(0.5, 0.15, 24, 12), byte_colour(51, 179, 230), "torus");
  c.translation = {0, -0.4, -1.5};
  c.rotation_axis = {1, 0, 0};
  c.rotation_degrees = 60;
  world.meshes = {a, b, c};
  world.camera.motion.velocity = {0.05, 0.02, 0};
  return world;
}

TEST(MesaVsAccumcl, PerspectiveTransformsAndMotion) {
  // One colour per mesh, so that only coverage and depth can differ: a
  // vertex within a rounding step of a 1/256 px boundary may snap to the
  // other side on one side: >= 99.9 % identical, no pixel beyond one pass's
  // share.
  REQUIRE_MESA();
  const int w = 160, h = 120;
  const World world = moving_world(false);
  const Scene scene = scene_of(world, w, h, kMovingBackground);
  RENDER_OR_SKIP(got, scene, mesa_options("box:width=1", 8), 0);
  const MesaFrame mesa = testing::mesa_render(world, w, h, scene.background, got->passes);
  const Agreement ag = compare(mesa, got->image);
  const int share = one_pass_share(got->passes);
  report("general", ag, share);
  EXPECT_GE(ag.identical_pct(), 99.9);
  EXPECT_LE(ag.max_diff, share) << "at " << ag.worst;
}

TEST(MesaVsAccumcl, InterpolatedVertexColours) {
  // The same scene with the sphere's colours interpolated from its
  // vertices': Gouraud interpolation rounds on both sides (float on Mesa's),
  // so it is held to the shaded scenes' bound: within one 8-bit level on >=
  // 99.5 % of pixels, none beyond one pass's share.
  REQUIRE_MESA();
  const int w = 160, h = 120;
  const World world = moving_world(true);
  const Scene scene = scene_of(world, w, h, kMovingBackground);
  RENDER_OR_SKIP(got, scene, mesa_options("box:width=1", 8), 0);
  const MesaFrame mesa = testing::mesa_render(world, w, h, scene.background, got->passes);
  const Agreement ag = compare(mesa, got->image);
  const int share = one_pass_share(got->passes);
  report("vertex_colours", ag, share);
  EXPECT_GE(ag.within_one_pct(), 99.5);
  EXPECT_LE(ag.max_diff, share) << "at " << ag.worst;
}

World lit_world() {
  World w = perspective_world();
  Light key;
  key.position = {1, 2, 3, 0};
  key.diffuse = {0.9, 0.9, 0.85};
  key.specular = {1, 1, 1};
  Light fill;
  fill.position = {-2, 0.5, 1, 1};  // positional
  fill.diffuse = {0.3, 0.35, 0.5};
  fill.specular = {0.2, 0.2, 0.2};
  fill.linear_attenuation = 0.1;
  w.lights = {key, fill};
  w.light_model.ambient = {0.15, 0.15, 0.15};
  return w;
}

Material shiny(std::array<double, 3> diffuse) {
  Material m;
  m.ambient = {0.2 * diffuse[0], 0.2 * diffuse[1], 0.2 * diffuse[2]};
  m.diffuse = {diffuse[0], diffuse[1], diffuse[2]};
  m.specular = {0.6, 0.6, 0.6};
  m.shininess = 40;
  return m;
}

void lit_case(Shading shading, bool local_viewer, const char* name) {
  const int w = 160, h = 120;
  World world = lit_world();
  world.light_model.local_viewer = local_viewer;
  MeshObject s = testing::lit_mesh(testing::uv_sphere(0.55, 16, 32), shiny({0.8, 0.2, 0.2}), "sphere");
  s.translation = {-0.5, 0, 0};
  s.shading = shading;
  s.motion.angular_velocity = 0.03;
  MeshObject t = testing::lit_mesh(testing::torus(0.4, 0.14, 32, 16), shiny({0.2, 0.6, 0.9}), "torus");
  t.translation = {0.6, 0, -0.3};
  t.rotation_axis = {1, 0, 0};
  t.rotation_degrees = 50;
  t.shading = shading;
  t.motion.velocity = {0, 0.1, 0};
  world.meshes = {s, t};
  const Scene scene = scene_of(world, w, h);
  std::string why;
  const std::optional<Rendered> got = render_accumcl(scene, mesa_options("box:width=1", 8), 0, &why);
  if (!got) GTEST_SKIP() << "accumcl does not render this 3D scene: " << why;
  const MesaFrame mesa = testing::mesa_render(world, w, h, scene.background, got->passes);
  const Agreement a = compare(mesa, got->image);
  const int share = one_pass_share(got->passes);
  report(name, a, share);
  EXPECT_GE(a.within_one_pct(), 99.5);
  EXPECT_LE(a.max_diff, share) << "at " << a.worst;
}

TEST(MesaVsAccumcl, LitSmooth) {
  REQUIRE_MESA();
  lit_case(Shading::Smooth, false, "lit_smooth");
}

TEST(MesaVsAccumcl, LitFlatLocalViewer) {
  REQUIRE_MESA();
  lit_case(Shading::Flat, true, "lit_flat");
}

TEST(MesaVsAccumcl, Textured) {
  // A checker-textured cube (repeat, 2 x 2 tiles a face) and a clamped
  // sphere, unlit and modulating a colour, under perspective: bilinear,
  // perspective-correct on both sides.
  REQUIRE_MESA();
  const int w = 160, h = 120;
  World world = perspective_world();
  auto cube_data = std::make_shared<MeshData>(*testing::cube(0.45));
  for (auto& uv : cube_data->uvs) uv = {uv[0] * 2, uv[1] * 2};
  MeshObject c = testing::unlit_mesh(cube_data, {1, 1, 1, 1}, "cube");
  c.primitives[0].texture = testing::checker_texture(16, 4, {0.9f, 0.9f, 0.9f, 1}, {0.1f, 0.3f, 0.8f, 1});
  c.translation = {-0.5, 0, 0};
  c.rotation_axis = {0.3, 1, 0.2};
  c.rotation_degrees = 35;
  c.motion.angular_velocity = 0.02;
  MeshObject s = testing::unlit_mesh(testing::uv_sphere(0.45, 16, 32), {1, 0.8f, 0.6f, 1}, "sphere");
  s.primitives[0].texture = testing::checker_texture(32, 8, {1, 1, 1, 1}, {0.8f, 0.1f, 0.1f, 1}, Wrap::Clamp);
  s.translation = {0.55, 0, -0.2};
  world.meshes = {c, s};
  const Scene scene = scene_of(world, w, h);
  RENDER_OR_SKIP(got, scene, mesa_options("box:width=1", 8), 0);
  const MesaFrame mesa = testing::mesa_render(world, w, h, scene.background, got->passes);
  const Agreement a = compare(mesa, got->image);
  const int share = one_pass_share(got->passes);
  report("textured", a, share);
  EXPECT_GE(a.within_one_pct(), 99.5);
  EXPECT_LE(a.max_diff, share) << "at " << a.worst;
}

// The two classic programs (the Red Book's accpersp.c and accdof.c, Haeberli
// & Akeley's antialiasing and depth of field): passes replayed from a table
// (ScheduleOptions::table, as --schedule FILE) on both sides.
std::shared_ptr<const std::vector<Pass>> red_book_table(bool lens) {
  auto t = std::make_shared<std::vector<Pass>>();
  for (const auto& j : testing::kRedBookJitter8) {
    Pass p;
    p.t = 0;
    p.weight = 1.0 / 8;
    if (lens) {
      // accdof.c: accPerspective(..., 0, 0, 0.33 j.x, 0.33 j.y, 5): the eye
      // jittered, the pixel not; (lu, lv) = j with aperture 0.33.
      p.lu = j[0];
      p.lv = j[1];
    } else {
      // accpersp.c: accPerspective(..., j.x, j.y, 0, 0, 1): pixdx = j.x,
      // pixdy = j.y, i.e. dx = -j.x, dy = +j.y.
      p.dx = -j[0];
      p.dy = j[1];
    }
    t->push_back(p);
  }
  return t;
}

void classic_case(const World& world, int w, int h, bool lens, const char* name) {
  RenderOptions o = mesa_options("box:width=1", 8);
  o.schedule.table = red_book_table(lens);
  const Scene scene = scene_of(world, w, h, {0.1f, 0.1f, 0.12f});
  std::string why;
  const std::optional<Rendered> got = render_accumcl(scene, o, 0, &why);
  if (!got) GTEST_SKIP() << "accumcl does not render this 3D scene: " << why;
  ASSERT_EQ(got->passes.size(), 8u);
  const MesaFrame mesa = testing::mesa_render(world, w, h, scene.background, got->passes);
  const Agreement a = compare(mesa, got->image);
  const int share = one_pass_share(got->passes);
  report(name, a, share);
  EXPECT_GE(a.within_one_pct(), 99.5);
  EXPECT_LE(a.max_diff, share) << "at " << a.worst;
}

TEST(MesaVsAccumcl, RedBookAntialiasingEightJitters) {
  // accpersp.c's scene: a few lit solids, still, 8 jittered projections.
  REQUIRE_MESA();
  World world = lit_world();
  MeshObject t = testing::lit_mesh(testing::torus(0.35, 0.12, 32, 16), shiny({0.8, 0.7, 0.2}), "torus");
  t.translation = {-0.7, 0.3, 0};
  t.rotation_axis = {1, 0, 0};
  t.rotation_degrees = 70;
  MeshObject s = testing::lit_mesh(testing::uv_sphere(0.35, 16, 32), shiny({0.2, 0.5, 0.9}), "sphere");
  s.translation = {0.1, -0.3, -0.4};
  MeshObject c = testing::lit_mesh(testing::cube(0.25), shiny({0.3, 0.8, 0.3}), "cube");
  c.translation = {0.75, 0.25, 0.2};
  c.rotation_axis = {1, 1, 0};
  c.rotation_degrees = 40;
  c.shading = Shading::Flat;
  world.meshes = {t, s, c};
  classic_case(world, 160, 120, false, "redbook_aa");
}

TEST(MesaVsAccumcl, RedBookDepthOfFieldEightLensPositions) {
  // accdof.c's setup: perspective 45 degrees, near 1, far 15, the eye
  // jittered by 0.33 j8 and focused at 5; solids at 3, 4, 5, 6 and 7 units,
  // the one at 5 in focus.
  REQUIRE_MESA();
  World world = lit_world();
  world.camera.yfov = 45;
  world.camera.near = 1;
  world.camera.far = 15;
  world.camera.position = {0, 0, 0};
  world.camera.target = {0, 0, -5};
  world.camera.aperture = 0.33;
  world.camera.focus = 5;
  const std::array<std::array<double, 3>, 5> colours{{{0.8, 0.2, 0.2}, {0.8, 0.6, 0.2}, {0.9, 0.9, 0.9},
                                                       {0.2, 0.7, 0.3}, {0.2, 0.4, 0.9}}};
  for (int i = 0; i < 5; ++i) {
    MeshObject m = testing::lit_mesh(testing::uv_sphere(0.45, 16, 32), shiny(colours[static_cast<std::size_t>(i)]), "sphere");
    m.translation = {-1.1 + 0.55 * i, -0.4 + 0.2 * i, -3.0 - i};
    world.meshes.push_back(m);
  }
  classic_case(world, 160, 120, true, "redbook_dof");
}

// The examples (examples/*_3d.json) through the scene loader: their meshes
// have the triangles their scripts define, and the spinning teapot and the
// depth-of-field scene match Mesa as the shaded scenes do.
TEST(MesaVsAccumcl, ExampleScenes) {
  REQUIRE_MESA();
  const std::string dir = std::string(ACCUMCL_SOURCE_DIR) + "/examples/";
  // make_fence_3d.py: 80 boards, each two pentagons (3 triangles) and five
  // sides (2); make_teapot.py: 32 patches x 2 x 12^2, less the 12 triangles
  // of each of the 8 patches (lid and bottom) with a row collapsed to a pole.
  EXPECT_EQ(load_scene(dir + "fence_3d.json").world->triangles(), 80 * (2 * 3 + 5 * 2));
  const std::int64_t teapot = 32 * 2 * 12 * 12 - 8 * 12;
  EXPECT_EQ(load_scene(dir + "teapot_3d.json").world->triangles(), teapot);
  EXPECT_EQ(load_scene(dir + "dof_3d.json").world->triangles(), 3 * teapot + 2);
  for (const char* name : {"teapot_3d", "dof_3d"}) {
    SCOPED_TRACE(name);
    Scene scene = load_scene(dir + name + ".json");
    scene.width /= 2;  // 240 x 160: seconds, not tens of them
    scene.height /= 2;
    std::string why;
    const std::optional<Rendered> got = render_accumcl(scene, mesa_options("box:width=1", 8), 0, &why);
    if (!got) GTEST_SKIP() << "accumcl does not render this 3D scene: " << why;
    const MesaFrame mesa = testing::mesa_render(*scene.world, scene.width, scene.height, scene.background, got->passes);
    const Agreement a = compare(mesa, got->image);
    const int share = one_pass_share(got->passes);
    report(std::string("example_") + name, a, share);
    EXPECT_GE(a.within_one_pct(), 99.5);
    EXPECT_LE(a.max_diff, share) << "at " << a.worst;
  }
}

// ---------------------------------------------------------------------------
// Fill rule: shared edges drawn once.

// A (n x n)-cell grid of the square [x0, x0 + size]^2 (image pixels), each
// cell two triangles, vertices jittered inside the square on the 1/256 px
// grid; and a fan of k triangles around a centre. Each triangle in its own
// colour, all at one depth.
std::vector<FlatTri> tessellated_plane(std::mt19937& rng, double x0, double y0, double size, int n) {
  std::vector<std::array<double, 2>> v;
  std::uniform_int_distribution<int> j(-40, 40);
  for (int i = 0; i <= n; ++i)
    for (int k = 0; k <= n; ++k) {
      double x = x0 + size * k / n, y = y0 + size * i / n;
      if (i != 0 && i != n && k != 0 && k != n) {
        x += j(rng) / 256.0;
        y += j(rng) / 256.0;
      }
      v.push_back({std::round(x * 256) / 256, std::round(y * 256) / 256});
    }
  std::vector<FlatTri> tris;
  int colour = 1;
  const auto at = [&](int i, int k) { return v[static_cast<std::size_t>(i * (n + 1) + k)]; };
  for (int i = 0; i < n; ++i)
    for (int k = 0; k < n; ++k) {
      auto c = [&] {
        const int q = colour++;
        return std::array<std::uint8_t, 3>{static_cast<std::uint8_t>(q % 251 + 1),
                                           static_cast<std::uint8_t>((q * 7) % 253 + 1),
                                           static_cast<std::uint8_t>((q * 13) % 241 + 1)};
      };
      tris.push_back({{{at(i, k), at(i + 1, k), at(i, k + 1)}}, 5.0, c()});
      tris.push_back({{{at(i, k + 1), at(i + 1, k), at(i + 1, k + 1)}}, 5.0, c()});
    }
  return tris;
}

std::vector<FlatTri> fan(double cx, double cy, double r, int k) {
  std::vector<FlatTri> tris;
  for (int i = 0; i < k; ++i) {
    const double a0 = 2 * testing::kScenePi * i / k, a1 = 2 * testing::kScenePi * (i + 1) / k;
    const auto p = [&](double a) {
      return std::array<double, 2>{std::round((cx + r * std::cos(a)) * 256) / 256,
                                   std::round((cy + r * std::sin(a)) * 256) / 256};
    };
    tris.push_back({{{{cx, cy}, p(a0), p(a1)}}, 4.0,
                    {static_cast<std::uint8_t>(20 + 7 * i), static_cast<std::uint8_t>(250 - 5 * i), 128}});
  }
  return tris;
}

TEST(MesaWorld, SharedEdgesAreDrawnOnce) {
  // Mesa's own count of hits per sample (additive blending): every sample
  // inside a tessellated plane or a fan exactly once.
  REQUIRE_MESA();
  const int w = 64, h = 64;
  std::mt19937 rng(5);
  std::vector<FlatTri> tris = tessellated_plane(rng, 4.0, 4.0, 32.0, 8);
  const std::vector<FlatTri> f = fan(48.5, 48.5, 12.25, 13);  // centre on a sample point
  tris.insert(tris.end(), f.begin(), f.end());
  const MesaFrame count = testing::mesa_coverage_count(flat_world(tris, w, h), w, h, MesaPass{});
  std::vector<FlatTri> plane_only(tris.begin(), tris.end() - static_cast<std::ptrdiff_t>(f.size()));
  int inside = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const int hits = count.at(x, y, 0);
      EXPECT_LE(hits, 1) << "(" << x << "," << y << ")";
      // Pixels well inside the plane's square (it is covered exactly).
      if (x >= 5 && x < 35 && y >= 5 && y < 35) {
        EXPECT_EQ(hits, 1) << "(" << x << "," << y << ")";
        ++inside;
      }
    }
  EXPECT_EQ(inside, 900);
  EXPECT_EQ(count.at(48, 48, 0), 1);  // the fan's centre sample
}

TEST(MesaVsAccumcl, FillRuleMatchesMesa) {
  // Each triangle of a tessellated plane and a fan in its own colour: which
  // triangle owns each sample shows the fill rule. Samples exactly on edges
  // (an axis-aligned grid through pixel centres), vertices 1/256 px apart.
  REQUIRE_MESA();
  const int w = 64, h = 64;
  std::mt19937 rng(6);
  std::vector<FlatTri> tris = tessellated_plane(rng, 2.5, 2.5, 28.0, 7);  // edges through pixel centres
  const std::vector<FlatTri> f = fan(46.5, 46.5, 14.0, 11);
  tris.insert(tris.end(), f.begin(), f.end());
  // Two slivers whose vertices are 1/256 px apart.
  tris.push_back({{{{40.5, 4.0}, {40.5 + 1 / 256.0, 4.0}, {40.5, 28.0}}}, 3.0, {255, 0, 0}});
  tris.push_back({{{{50.0, 5.5}, {60.0, 5.5 + 1 / 256.0}, {50.0, 5.5 + 1 / 128.0}}}, 3.0, {0, 255, 0}});
  const World world = flat_world(tris, w, h);
  {
    // The Mesa side is what the brute force says, first.
    const MesaFrame mesa = testing::mesa_draw_pass(world, w, h, {0, 0, 0}, MesaPass{});
    std::string first;
    ASSERT_EQ(count_differences(mesa, brute_force(tris, w, h, {0, 0, 0}, 0, 0), &first), 0) << first;
  }
  const Scene scene = scene_of(world, w, h);
  RENDER_OR_SKIP(got, scene, mesa_options("box:width=1", 1), 0);
  const MesaFrame mesa = testing::mesa_render(world, w, h, scene.background, got->passes);
  const Agreement a = compare(mesa, got->image);
  report("fill_rule", a, one_pass_share(got->passes));
  EXPECT_EQ(a.identical, a.pixels) << "max diff " << a.max_diff << " at " << a.worst;
}

}  // namespace
}  // namespace accumcl
