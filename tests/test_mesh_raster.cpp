// The triangle rasterizer (kernels/mesh_raster.cl) against its C++ reference
// (mesh_reference_pass: kernels/mesh_raster.h over every triangle, no bins),
// and the fill rule, depth test and interpolation against their definitions.
#include "accumcl/accum_buffer.hpp"
#include "accumcl/error.hpp"
#include "accumcl/filter.hpp"
#include "accumcl/mesh_renderer.hpp"
#include "device_fixture.hpp"
#include "mesh_testing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#if ACCUMCL_HAVE_OSMESA
#include <GL/gl.h>
#include <GL/osmesa.h>
#endif

namespace accumcl {
namespace {

using testing::fixed_vertex;
using testing::flat_triangle;

constexpr std::int32_t P = 256;  // one pixel in fixed point

// One pass of `tris` through MeshRenderer::rasterize, downloaded.
Image draw_pass(const Device& device, const Scene& scene, ColorFormat color,
                const std::vector<ScreenTriangle>& tris, const std::vector<SpatialSample>& pattern,
                const std::vector<const Texture*>& textures = {}, int channels = 4) {
  AccumConfig config;
  config.width = scene.width;
  config.height = scene.height;
  config.channels = channels;
  config.color = color;
  auto r = testing::mesh_renderer(device, scene, config, 1, {false},
                                  [tris](const PassView&) { return std::vector<std::vector<ScreenTriangle>>{tris}; },
                                  textures);
  r->set_pattern(pattern);
  const Pass pass{0.0, 1.0, 0, 0, 0, 0};
  r->set_passes(0, std::span<const Pass>(&pass, 1));
  AccumBuffer buffer(device, config);
  r->rasterize(0, buffer.color_buffer());
  return buffer.download_color();
}

// The reference's colours as the colour buffer of `color` holds them.
Image expected_pass(const Scene& scene, ColorFormat color, const std::vector<ScreenTriangle>& tris,
                    const std::vector<SpatialSample>& pattern,
                    const std::vector<const Texture*>& textures = {}, int channels = 4) {
  const auto ref = mesh_reference_pass(tris, textures, pattern, scene.background,
                                       Rect{0, 0, scene.width, scene.height});
  Image img(scene.width, scene.height, channels);
  for (int y = 0; y < scene.height; ++y)
    for (int x = 0; x < scene.width; ++x)
      for (int c = 0; c < channels; ++c) {
        const float v = ref[static_cast<std::size_t>(y * scene.width + x)][static_cast<std::size_t>(c)];
        img.at(x, y, c) = color == ColorFormat::Unorm8 ? unorm8_to_float(unorm8_from_float(v)) : v;
      }
  return img;
}

// Bits differing between two images (0: identical).
std::size_t differing(const Image& a, const Image& b) {
  EXPECT_EQ(a.pixels.size(), b.pixels.size());
  std::size_t n = 0;
  for (std::size_t i = 0; i < std::min(a.pixels.size(), b.pixels.size()); ++i)
    n += std::memcmp(&a.pixels[i], &b.pixels[i], sizeof(float)) != 0;
  return n;
}

Texture make_texture(std::mt19937& rng, int w, int h, Wrap wrap) {
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  Texture t;
  t.path = "test";
  t.width = w;
  t.height = h;
  t.wrap_s = t.wrap_t = wrap;
  for (int i = 0; i < w * h; ++i) t.texels.push_back({u(rng), u(rng), u(rng), u(rng)});
  return t;
}

// Random triangles over and around a w x h frame: overlapping, at random
// depths (some equal), perspective weights, a third textured.
std::vector<ScreenTriangle> soup(std::mt19937& rng, int w, int h, int n) {
  std::uniform_int_distribution<std::int32_t> x(-8 * P, (w + 8) * P), y(-8 * P, (h + 8) * P);
  std::uniform_int_distribution<int> small(-6 * P, 6 * P), kind(0, 5);
  std::uniform_real_distribution<float> u(0.0f, 1.0f), iw(0.2f, 3.0f), uv(-2.0f, 3.0f);
  std::vector<ScreenTriangle> out;
  for (int i = 0; i < n; ++i) {
    ScreenTriangle t;
    const std::int32_t cx = x(rng), cy = y(rng);
    const bool big = kind(rng) == 0;
    const float z = kind(rng) == 1 ? 0.5f : u(rng);
    for (std::size_t k = 0; k < 3; ++k) {
      const std::int32_t vx = big ? x(rng) : cx + small(rng), vy = big ? y(rng) : cy + small(rng);
      t.v[k] = fixed_vertex(vx, vy, z == 0.5f ? z : u(rng), {u(rng), u(rng), u(rng), u(rng)}, iw(rng),
                            {uv(rng), uv(rng)});
    }
    const int k = kind(rng);
    t.texture = k < 2 ? k : -1;
    out.push_back(t);
  }
  return out;
}

struct SoupCase {
  ColorFormat color;
  int samples;
};

class MeshRasterSoup : public testing::DeviceTest, public ::testing::WithParamInterface<SoupCase> {};

TEST_P(MeshRasterSoup, KernelEqualsReferenceBitForBit) {
  std::mt19937 rng(1234 + GetParam().samples);
  const Scene scene = testing::mesh_test_scene(61, 37, {0.1f, 0.2f, 0.3f});
  const Texture repeat = make_texture(rng, 5, 3, Wrap::Repeat);
  const Texture clamp = make_texture(rng, 4, 7, Wrap::Clamp);
  const std::vector<const Texture*> textures{&repeat, &clamp};
  const auto tris = soup(rng, scene.width, scene.height, 300);
  const auto box = parse_filter("box:width=1");
  const auto pattern = make_spatial_pattern(box.get(), GetParam().samples);
  const Image got = draw_pass(device(), scene, GetParam().color, tris, pattern, textures);
  const Image want = expected_pass(scene, GetParam().color, tris, pattern, textures);
  EXPECT_EQ(differing(got, want), 0u);
  // The soup covers most of the frame: few pixels are the bare background.
  const Image bare = expected_pass(scene, GetParam().color, {}, pattern, textures);
  std::size_t background = 0;
  for (std::size_t p = 0; p < got.pixels.size(); p += 4)
    background += std::memcmp(&got.pixels[p], &bare.pixels[p], 4 * sizeof(float)) == 0;
  EXPECT_LT(background, static_cast<std::size_t>(scene.width * scene.height / 4));
}

INSTANTIATE_TEST_SUITE_P(Formats, MeshRasterSoup,
                         ::testing::Values(SoupCase{ColorFormat::Fp32, 1}, SoupCase{ColorFormat::Unorm8, 1},
                                           SoupCase{ColorFormat::Fp32, 5}, SoupCase{ColorFormat::Unorm8, 4}));

// A grid of quads split into triangles (both diagonals, alternating), its
// vertices moved off the grid by a random sub-pixel amount, shared by the
// neighbouring quads; it covers well beyond the frame.
std::vector<ScreenTriangle> tessellated_plane(std::mt19937& rng, int w, int h, int cell) {
  std::uniform_int_distribution<int> jitter(-cell * P / 3, cell * P / 3);
  const int nx = (w + 4 * cell) / cell + 1, ny = (h + 4 * cell) / cell + 1;
  std::vector<std::array<std::int32_t, 2>> v;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i)
      v.push_back({(i * cell - 2 * cell) * P + jitter(rng), (j * cell - 2 * cell) * P + jitter(rng)});
  // Some vertices exactly on pixel centres, edges through samples.
  for (std::size_t k = 0; k < v.size(); k += 3) {
    v[k][0] = (v[k][0] / P) * P + P / 2;
    v[k][1] = (v[k][1] / P) * P + P / 2;
  }
  std::vector<ScreenTriangle> out;
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  auto at = [&](int i, int j) { return v[static_cast<std::size_t>(j * nx + i)]; };
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const auto a = at(i, j), b = at(i + 1, j), c = at(i + 1, j + 1), d = at(i, j + 1);
      const std::array<float, 4> c1{u(rng), u(rng), u(rng), 1}, c2{u(rng), u(rng), u(rng), 1};
      if ((i + j) % 2 == 0) {
        out.push_back(flat_triangle({a, b, c}, 0.5f, c1));
        out.push_back(flat_triangle({a, d, c}, 0.5f, c2));  // the other orientation
      } else {
        out.push_back(flat_triangle({a, b, d}, 0.5f, c1));
        out.push_back(flat_triangle({b, c, d}, 0.5f, c2));
      }
    }
  return out;
}

// Every sample of pixels and of the 1/256-px lattice near a point.
std::vector<std::array<int, 2>> lattice(int x0, int y0, int x1, int y1, int step) {
  std::vector<std::array<int, 2>> s;
  for (int y = y0; y <= y1; y += step)
    for (int x = x0; x <= x1; x += step) s.push_back({x, y});
  return s;
}

TEST(MeshFillRule, TessellatedPlaneCoversEverySampleOnce) {
  std::mt19937 rng(7);
  const auto plane = tessellated_plane(rng, 40, 30, 3);
  // Every 1/256-px position over a 20 x 20 px window, each 3rd (coprime to
  // the cells, so edges and vertices are met), and every pixel centre.
  auto samples = lattice(0, 0, 20 * P, 20 * P, 3);
  const auto centres = lattice(P / 2, P / 2, 40 * P, 30 * P, P);
  samples.insert(samples.end(), centres.begin(), centres.end());
  const auto hits = mesh_sample_hits(plane, samples);
  std::size_t wrong = 0;
  for (std::size_t i = 0; i < hits.size(); ++i) wrong += hits[i] != 1;
  EXPECT_EQ(wrong, 0u) << "of " << hits.size() << " samples";
}

TEST(MeshFillRule, FanAroundOneVertexCoversEverySampleOnce) {
  // 16 triangles around a vertex on a pixel centre, their outer vertices on
  // a circle rounded to the fixed grid; a few edges exactly axis-aligned.
  const std::array<std::int32_t, 2> c{10 * P + P / 2, 10 * P + P / 2};
  std::vector<std::array<std::int32_t, 2>> rim;
  for (int k = 0; k < 16; ++k) {
    const double a = 2 * 3.14159265358979323846 * k / 16;
    rim.push_back({c[0] + static_cast<std::int32_t>(std::lround(8 * P * std::cos(a))),
                   c[1] + static_cast<std::int32_t>(std::lround(8 * P * std::sin(a)))});
  }
  std::vector<ScreenTriangle> fan;
  for (int k = 0; k < 16; ++k)
    fan.push_back(flat_triangle({c, rim[static_cast<std::size_t>(k)], rim[static_cast<std::size_t>((k + 1) % 16)]},
                                0.5f, {1, 1, 1, 1}));
  // Inside the rim's inscribed circle (radius 8 cos(pi/16) > 7.8 px).
  std::vector<std::array<int, 2>> samples;
  for (const auto& s : lattice(c[0] - 5 * P, c[1] - 5 * P, c[0] + 5 * P, c[1] + 5 * P, 7)) samples.push_back(s);
  for (const auto& s : lattice(c[0] - 3, c[1] - 3, c[0] + 3, c[1] + 3, 1)) samples.push_back(s);
  const auto hits = mesh_sample_hits(fan, samples);
  for (std::size_t i = 0; i < hits.size(); ++i)
    EXPECT_EQ(hits[i], 1) << "sample (" << samples[i][0] << ", " << samples[i][1] << ")";
  EXPECT_EQ(mesh_sample_hits(fan, {c})[0], 1);
}

// The rule itself, in y-down window coordinates: llvmpipe's "left or bottom
// edge (GL, y up) inside" is the left edge and the edge below the interior.
TEST(MeshFillRule, SampleOnAnEdgeLandsByTheRule) {
  const std::int32_t X = 5 * P + P / 2, Y = 5 * P + P / 2;  // pixel (5, 5)'s centre
  // A vertical edge through the sample: the triangle right of it (its left
  // edge) takes it, the one left of it (its right edge) does not.
  const auto right = flat_triangle({{{X, Y - 3 * P}, {X + 3 * P, Y}, {X, Y + 3 * P}}}, 0.5f, {1, 0, 0, 1});
  const auto left = flat_triangle({{{X, Y - 3 * P}, {X, Y + 3 * P}, {X - 3 * P, Y}}}, 0.5f, {0, 1, 0, 1});
  EXPECT_EQ(mesh_sample_hits({right}, {{X, Y}})[0], 1);
  EXPECT_EQ(mesh_sample_hits({left}, {{X, Y}})[0], 0);
  // A horizontal edge through it: the triangle above it (the edge is its
  // bottom) takes it, the one below (its top) does not.
  const auto above = flat_triangle({{{X - 3 * P, Y}, {X + 3 * P, Y}, {X, Y - 3 * P}}}, 0.5f, {0, 0, 1, 1});
  const auto below = flat_triangle({{{X - 3 * P, Y}, {X, Y + 3 * P}, {X + 3 * P, Y}}}, 0.5f, {1, 1, 0, 1});
  EXPECT_EQ(mesh_sample_hits({above}, {{X, Y}})[0], 1);
  EXPECT_EQ(mesh_sample_hits({below}, {{X, Y}})[0], 0);
  // A vertex on it: of the four triangles meeting there, only the one
  // whose left and bottom edges meet at it.
  const auto ur = flat_triangle({{{X, Y}, {X + 3 * P, Y}, {X, Y - 3 * P}}}, 0.5f, {1, 1, 1, 1});
  const auto ul = flat_triangle({{{X, Y}, {X, Y - 3 * P}, {X - 3 * P, Y}}}, 0.5f, {1, 1, 1, 1});
  const auto lr = flat_triangle({{{X, Y}, {X, Y + 3 * P}, {X + 3 * P, Y}}}, 0.5f, {1, 1, 1, 1});
  const auto ll = flat_triangle({{{X, Y}, {X - 3 * P, Y}, {X, Y + 3 * P}}}, 0.5f, {1, 1, 1, 1});
  EXPECT_EQ(mesh_sample_hits({ur}, {{X, Y}})[0], 1);
  EXPECT_EQ(mesh_sample_hits({ul}, {{X, Y}})[0], 0);
  EXPECT_EQ(mesh_sample_hits({lr}, {{X, Y}})[0], 0);
  EXPECT_EQ(mesh_sample_hits({ll}, {{X, Y}})[0], 0);
  // Through the kernel: pixel (5, 5) of the vertical pair is red, of the
  // horizontal pair blue.
  const Scene scene = testing::mesh_test_scene(11, 11);
  const std::vector<SpatialSample> centre{{0, 0, 1}};
  const Image v = draw_pass(testing::shared_device(), scene, ColorFormat::Fp32, {left, right}, centre);
  EXPECT_EQ(v.at(5, 5, 0), 1.0f);
  EXPECT_EQ(v.at(5, 5, 1), 0.0f);
}

// Vertices 1/256 px apart: a sliver one fixed step wide covers the samples
// that its edges' rule gives it and no other.
TEST(MeshFillRule, VerticesOneStepApart) {
  const std::int32_t X = 5 * P + P / 2, Y = 5 * P + P / 2;
  // Vertical sliver [X, X + 1] x [Y - 2P, Y + 2P]: its left edge holds the
  // samples at X, its right edge (X + 1) does not.
  const auto a = flat_triangle({{{X, Y - 2 * P}, {X + 1, Y - 2 * P}, {X + 1, Y + 2 * P}}}, 0.5f, {1, 1, 1, 1});
  const auto b = flat_triangle({{{X, Y - 2 * P}, {X + 1, Y + 2 * P}, {X, Y + 2 * P}}}, 0.5f, {1, 1, 1, 1});
  const auto hits = mesh_sample_hits({a, b}, {{X, Y}, {X + 1, Y}, {X - 1, Y}, {X, Y - 2 * P}, {X, Y + 2 * P}});
  EXPECT_EQ(hits[0], 1);  // on the left edge
  EXPECT_EQ(hits[1], 0);  // on the right edge
  EXPECT_EQ(hits[2], 0);  // outside
  EXPECT_EQ(hits[3], 0);  // the top edge (y down: the edge above the interior)
  EXPECT_EQ(hits[4], 1);  // the bottom edge, at the left edge's end
  // A triangle that snapping made one step high: a sample on its bottom edge only.
  const auto flat = flat_triangle({{{X - 2 * P, Y}, {X + 2 * P, Y}, {X, Y - 1}}}, 0.5f, {1, 1, 1, 1});
  EXPECT_EQ(mesh_sample_hits({flat}, {{X, Y}, {X, Y - 1}})[0], 1);
  EXPECT_EQ(mesh_sample_hits({flat}, {{X, Y}, {X, Y - 1}})[1], 0);
  // Zero area (three vertices on one line) is skipped.
  const auto line = flat_triangle({{{X, Y}, {X + P, Y + P}, {X + 2 * P, Y + 2 * P}}}, 0.5f, {1, 1, 1, 1});
  EXPECT_EQ(mesh_sample_hits({line}, {{X + P, Y + P}})[0], 0);
}

// Against Mesa's llvmpipe itself (OSMesa): triangles with vertices on the
// 1/256-px grid, many on pixel centres and with edges through them, drawn
// one at a time under glOrtho over a 32 x 32 frame (a power of two, so the
// viewport transform is exact and no vertex moves): each pixel centre is
// covered by Mesa exactly where the fill rule (mesh_sample_hits) says.
TEST(MeshFillRule, CoverageEqualsMesaLlvmpipe) {
#if ACCUMCL_HAVE_OSMESA
  constexpr int N = 32;
  std::vector<unsigned char> fb(N * N * 4);
  OSMesaContext ctx = OSMesaCreateContextExt(OSMESA_RGBA, 0, 0, 0, nullptr);
  ASSERT_NE(ctx, nullptr);
  ASSERT_TRUE(OSMesaMakeCurrent(ctx, fb.data(), GL_UNSIGNED_BYTE, N, N));
  glViewport(0, 0, N, N);
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glOrtho(0, N, 0, N, -1, 1);
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glDisable(GL_DITHER);
  std::mt19937 rng(99);
  // Vertex coordinates: pixel centres, plus 0 to 2 steps of 1/256 either way
  // half of the time.
  std::uniform_int_distribution<int> cell(2, N - 3), step(-2, 2), coin(0, 1), spread(-6, 6);
  std::vector<std::array<int, 2>> centres;
  for (int y = 0; y < N; ++y)
    for (int x = 0; x < N; ++x) centres.push_back({x * P + P / 2, y * P + P / 2});
  std::size_t checked = 0, on_edges = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const int cx = cell(rng), cy = cell(rng);
    ScreenTriangle t;
    for (std::size_t k = 0; k < 3; ++k) {
      int x = (cx + spread(rng)) * P + P / 2, y = (cy + spread(rng)) * P + P / 2;
      if (coin(rng)) x += step(rng);
      if (coin(rng)) y += step(rng);
      t.v[k] = fixed_vertex(std::clamp(x, 0, N * P), std::clamp(y, 0, N * P));
    }
    glClearColor(0, 0, 0, 1);
    glClear(GL_COLOR_BUFFER_BIT);
    glColor3f(1, 1, 1);
    glBegin(GL_TRIANGLES);
    // GL's window y is up: y_gl = N - y.
    for (const ScreenVertex& v : t.v) glVertex2d(v.x / 256.0, N - v.y / 256.0);
    glEnd();
    glFinish();
    const auto hits = mesh_sample_hits({t}, centres);
    for (int y = 0; y < N; ++y)
      for (int x = 0; x < N; ++x) {
        const bool mesa = fb[static_cast<std::size_t>(((N - 1 - y) * N + x) * 4)] > 127;
        const bool ours = hits[static_cast<std::size_t>(y * N + x)] == 1;
        ASSERT_EQ(ours, mesa) << "trial " << trial << ", pixel (" << x << ", " << y << ") of triangle ("
                              << t.v[0].x << "," << t.v[0].y << ") (" << t.v[1].x << "," << t.v[1].y << ") ("
                              << t.v[2].x << "," << t.v[2].y << ")";
        ++checked;
      }
    // How many centres lie exactly on an edge of this triangle (the cases the
    // rule decides).
    for (const auto& c : centres) {
      for (std::size_t k = 0; k < 3; ++k) {
        const ScreenVertex &a = t.v[k], &b = t.v[(k + 1) % 3];
        const long long e = static_cast<long long>(b.x - a.x) * (c[1] - a.y) -
                            static_cast<long long>(b.y - a.y) * (c[0] - a.x);
        const bool within = std::min(a.x, b.x) <= c[0] && c[0] <= std::max(a.x, b.x) &&
                            std::min(a.y, b.y) <= c[1] && c[1] <= std::max(a.y, b.y);
        if (e == 0 && within) ++on_edges;
      }
    }
  }
  OSMesaDestroyContext(ctx);
  EXPECT_GT(on_edges, 500u) << "samples exactly on edges among " << checked;
#else
  GTEST_SKIP() << "built without OSMesa (libosmesa6-dev)";
#endif
}

class MeshRasterDepth : public testing::DeviceTest {};

// Two triangles over the whole frame: the nearer wins whatever the order,
// the first drawn at an equal depth (GL_LESS), and depth 1 (the far plane)
// is not drawn over the background.
TEST_F(MeshRasterDepth, LessWinsAndTiesGoToTheFirst) {
  const Scene scene = testing::mesh_test_scene(8, 8, {0, 0, 1});
  const std::int32_t big = 40 * P;
  auto cover = [&](float z, std::array<float, 4> c) {
    return flat_triangle({{{-big, -big}, {3 * big, -big}, {-big, 3 * big}}}, z, c);
  };
  const std::vector<SpatialSample> centre{{0, 0, 1}};
  const std::array<float, 4> red{1, 0, 0, 1}, green{0, 1, 0, 1};
  auto top = [&](const std::vector<ScreenTriangle>& t) {
    const Image img = draw_pass(device(), scene, ColorFormat::Fp32, t, centre);
    return std::array<float, 3>{img.at(3, 3, 0), img.at(3, 3, 1), img.at(3, 3, 2)};
  };
  EXPECT_EQ(top({cover(0.25f, red), cover(0.75f, green)}), (std::array<float, 3>{1, 0, 0}));
  EXPECT_EQ(top({cover(0.75f, green), cover(0.25f, red)}), (std::array<float, 3>{1, 0, 0}));
  EXPECT_EQ(top({cover(0.5f, green), cover(0.5f, red)}), (std::array<float, 3>{0, 1, 0}));
  EXPECT_EQ(top({cover(1.0f, red)}), (std::array<float, 3>{0, 0, 1}));
  // Depth interpolated across a triangle: a tilted one (z 0 at the left, 1
  // at the right) against a flat one at z = 1/2 crosses it at x = 4 px.
  ScreenTriangle tilt;
  tilt.v[0] = fixed_vertex(0, -big, 0.0f, red);
  tilt.v[1] = fixed_vertex(8 * P, -big, 1.0f, red);
  tilt.v[2] = fixed_vertex(0, big, 0.0f, red);
  const Image img = draw_pass(device(), scene, ColorFormat::Fp32, {cover(0.5f, green), tilt}, centre);
  for (int x = 0; x < 8; ++x)
    EXPECT_EQ(img.at(x, 3, 0), x < 4 ? 1.0f : 0.0f) << "x = " << x;
}

// Perspective-correct colour: along a triangle whose right vertex has
// 1/w = 1/4, the colour at screen fraction s is s/4 / (1 - s + s/4) of the way.
TEST_F(MeshRasterDepth, ColoursInterpolatePerspectiveCorrectly) {
  const Scene scene = testing::mesh_test_scene(16, 4);
  ScreenTriangle t;
  t.v[0] = fixed_vertex(0, -16 * P, 0.5f, {0, 0, 0, 1}, 1.0f);
  t.v[1] = fixed_vertex(0, 16 * P, 0.5f, {0, 0, 0, 1}, 1.0f);
  t.v[2] = fixed_vertex(16 * P, 0, 0.5f, {1, 1, 1, 1}, 0.25f);
  const std::vector<SpatialSample> centre{{0, 0, 1}};
  const Image img = draw_pass(device(), scene, ColorFormat::Fp32, {t}, centre);
  for (int x = 0; x < 12; ++x) {
    // Row 1's centre (y = 1.5): inside while x + 1/2 < 16 (1 - |1.5| / 16) .
    const double s = (x + 0.5) / 16.0;
    const double want = s / 4 / ((1 - s) + s / 4);
    EXPECT_NEAR(img.at(x, 1, 0), want, 1e-5) << "x = " << x;
  }
}

// Bilinear texturing (GL_LINEAR, repeat and clamp) against its definition on
// a 2 x 2 texture under an affine (1/w = 1) square.
TEST_F(MeshRasterDepth, TextureIsBilinearWithRepeatAndClamp) {
  const Scene scene = testing::mesh_test_scene(8, 8);
  Texture tex;
  tex.width = 2;
  tex.height = 2;
  tex.texels = {{0, 0, 0, 1}, {1, 0, 0, 1}, {0, 1, 0, 1}, {1, 1, 0, 1}};
  for (Wrap wrap : {Wrap::Repeat, Wrap::Clamp}) {
    tex.wrap_s = tex.wrap_t = wrap;
    // u = x / 8 * 2 over the frame (two repeats), v = y / 8 * 2.
    auto vert = [](std::int32_t x, std::int32_t y) {
      return fixed_vertex(x * P, y * P, 0.5f, {1, 1, 1, 1}, 1.0f, {x / 4.0f, y / 4.0f});
    };
    ScreenTriangle a, b;
    a.v = {vert(0, 0), vert(8, 0), vert(8, 8)};
    b.v = {vert(0, 0), vert(8, 8), vert(0, 8)};
    a.texture = b.texture = 0;
    const Image img = draw_pass(device(), scene, ColorFormat::Fp32, {a, b}, {{0, 0, 1}}, {&tex});
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) {
        auto channel = [&](double u) {  // texel column i's red is i; green is the row
          double s = u * 2 - 0.5;
          if (wrap == Wrap::Clamp) s = std::clamp(u, 0.0, 1.0) * 2 - 0.5;
          else s = (u - std::floor(u)) * 2 - 0.5;
          const double f = s - std::floor(s);
          auto texel = [&](int i) {
            if (wrap == Wrap::Clamp) return static_cast<double>(std::clamp(i, 0, 1));
            return static_cast<double>(((i % 2) + 2) % 2);
          };
          const int i0 = static_cast<int>(std::floor(s));
          return texel(i0) * (1 - f) + texel(i0 + 1) * f;
        };
        EXPECT_NEAR(img.at(x, y, 0), channel((x + 0.5) / 4), 1e-6) << x << "," << y;
        EXPECT_NEAR(img.at(x, y, 1), channel((y + 0.5) / 4), 1e-6) << x << "," << y;
      }
  }
}

// A texture whose size and texels disagree (an empty one) is refused with
// its path, not read past or divided by zero.
TEST(MeshTextures, AnEmptyTextureIsRefusedByName) {
  Texture t;
  t.path = "empty.png";
  try {
    (void)mesh_reference_pass({}, {&t}, {{0, 0, 1}}, {0, 0, 0}, Rect{0, 0, 2, 2});
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), "empty.png: a texture of 0 x 0 texels with 0 stored");
  }
}

}  // namespace
}  // namespace accumcl
