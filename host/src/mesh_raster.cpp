// The triangle rasterizer's host side and C++ reference: triangle setup, the
// per-pass bins and the texture table (mesh_setup.hpp), and one pass drawn
// with kernels/mesh_raster.h's arithmetic over every triangle
// (mesh_reference_pass). Compiled with -ffp-contract=off (CMakeLists.txt),
// so that the shared header computes here what it computes in the kernels.
#include "accumcl/mesh_renderer.hpp"

#include <math.h>

#include "accumcl/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <string>

#include "mesh_setup.hpp"

namespace accumcl {

static_assert(sizeof(MeshTri) == 88, "MeshTri: the kernels' layout");
static_assert(offsetof(MeshTri, a) == 24 && offsetof(MeshTri, xmin) == 48 &&
                  offsetof(MeshTri, z) == 64 && offsetof(MeshTri, inv_area) == 76 &&
                  offsetof(MeshTri, rule) == 80 && offsetof(MeshTri, zmin) == 84,
              "MeshTri: the kernels' layout");
static_assert(sizeof(MeshAttr) == 88 && offsetof(MeshAttr, texture) == 12 &&
                  offsetof(MeshAttr, color) == 16 && offsetof(MeshAttr, uv) == 64,
              "MeshAttr: the kernels' layout");
static_assert(sizeof(MeshTexture) == 16, "MeshTexture: the kernels' layout");

bool make_mesh_tri(const ScreenTriangle& s, MeshTri& t, MeshAttr& attr) {
  long long x[3], y[3];
  for (int i = 0; i < 3; ++i) {
    x[i] = s.v[static_cast<std::size_t>(i)].x;
    y[i] = s.v[static_cast<std::size_t>(i)].y;
    if (x[i] < -kMeshCoordLimit || x[i] > kMeshCoordLimit || y[i] < -kMeshCoordLimit ||
        y[i] > kMeshCoordLimit)
      return false;
  }
  const long long area = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
  if (area == 0) return false;
  // Vertex order: positive orientation (every edge function positive inside).
  const int idx[3] = {0, area > 0 ? 1 : 2, area > 0 ? 2 : 1};
  const long long a2 = area > 0 ? area : -area;
  long long X[3], Y[3];
  for (int i = 0; i < 3; ++i) {
    X[i] = x[idx[i]];
    Y[i] = y[idx[i]];
  }
  t = MeshTri{};
  t.rule = 0;
  for (int i = 0; i < 3; ++i) {
    // Edge i: from vertex j to vertex k, opposite vertex i.
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    const long long a = Y[j] - Y[k], b = X[k] - X[j];
    t.a[i] = static_cast<int>(a);
    t.b[i] = static_cast<int>(b);
    t.c[i] = (Y[k] - Y[j]) * X[j] - (X[k] - X[j]) * Y[j];
    // llvmpipe's rule in y-down coordinates: the left edge (interior to its
    // right: a > 0) and the horizontal edge below the interior (b < 0).
    if (a > 0 || (a == 0 && b < 0)) t.rule |= 1 << i;
  }
  t.xmin = static_cast<int>(std::min({X[0], X[1], X[2]}));
  t.xmax = static_cast<int>(std::max({X[0], X[1], X[2]}));
  t.ymin = static_cast<int>(std::min({Y[0], Y[1], Y[2]}));
  t.ymax = static_cast<int>(std::max({Y[0], Y[1], Y[2]}));
  t.inv_area = 1.0f / static_cast<float>(a2);
  attr = MeshAttr{};
  for (int i = 0; i < 3; ++i) {
    const ScreenVertex& v = s.v[static_cast<std::size_t>(idx[i])];
    t.z[i] = v.z;
    attr.inv_w[i] = v.inv_w;
    for (int c = 0; c < 4; ++c) attr.color[4 * i + c] = v.color[static_cast<std::size_t>(c)];
    attr.uv[2 * i] = v.uv[0];
    attr.uv[2 * i + 1] = v.uv[1];
  }
  attr.texture = s.texture;
  t.zmin = std::min({t.z[0], t.z[1], t.z[2]});
  return true;
}

MeshTiles mesh_tiles(const Rect& region, int width, int height) {
  return {(region.width + width - 1) / width, (region.height + height - 1) / height, width, height};
}

namespace {
// The tiles [c0, c1] x [r0, r1] a triangle's box can reach; false: none.
// floor(a / b) for b > 0.
long long floor_div(long long a, long long b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }

// The pattern's reach in 1/256 px, rounded up, plus two steps for the snap.
long long reach_fixed(double reach) { return static_cast<long long>(std::ceil(reach * 256.0)) + 2; }

// The bins [c0, c1] x [r0, r1] a triangle's box can reach; false: none. A
// sample of pixel p lies within the reach R of p + 1/2: p's samples can meet
// the box only for p in [floor((min - 128 - R) / 256), floor((max - 128 + R)
// / 256)], widened by one pixel each way, in integers.
bool tile_range(const MeshTri& t, const Rect& region, const MeshTiles& tiles, long long R, int& c0,
                int& c1, int& r0, int& r1) {
  const long long px0 = floor_div(t.xmin - 128 - R, 256) - 1, px1 = floor_div(t.xmax - 128 + R, 256) + 1;
  const long long py0 = floor_div(t.ymin - 128 - R, 256) - 1, py1 = floor_div(t.ymax - 128 + R, 256) + 1;
  const long long x0 = floor_div(px0 - region.x, tiles.width), x1 = floor_div(px1 - region.x, tiles.width);
  const long long y0 = floor_div(py0 - region.y, tiles.height), y1 = floor_div(py1 - region.y, tiles.height);
  if (x1 < 0 || y1 < 0 || x0 >= tiles.cols || y0 >= tiles.rows) return false;
  c0 = static_cast<int>(std::max(x0, 0LL));
  c1 = static_cast<int>(std::min<long long>(x1, tiles.cols - 1));
  r0 = static_cast<int>(std::max(y0, 0LL));
  r1 = static_cast<int>(std::min<long long>(y1, tiles.rows - 1));
  return true;
}
}  // namespace

void bin_pass(const std::vector<MeshTri>& tris, const std::vector<int>& order, const Rect& region,
              const MeshTiles& tiles, double reach, std::vector<int>& first, std::vector<int>& list,
              std::vector<int>& scratch) {
  const auto n = static_cast<std::size_t>(tiles.count());
  scratch.assign(n, 0);
  const long long R = reach_fixed(reach);
  int c0, c1, r0, r1;
  for (int i : order) {
    if (!tile_range(tris[static_cast<std::size_t>(i)], region, tiles, R, c0, c1, r0, r1)) continue;
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c) ++scratch[static_cast<std::size_t>(r * tiles.cols + c)];
  }
  int next = static_cast<int>(list.size());
  for (int r = 0; r < tiles.rows; ++r) {
    for (int c = 0; c < tiles.cols; ++c) {
      const auto k = static_cast<std::size_t>(r * tiles.cols + c);
      first.push_back(next);
      const int count = scratch[k];
      scratch[k] = next;
      next += count;
    }
    first.push_back(next);
  }
  list.resize(static_cast<std::size_t>(next));
  for (int i : order) {
    if (!tile_range(tris[static_cast<std::size_t>(i)], region, tiles, R, c0, c1, r0, r1)) continue;
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c)
        list[static_cast<std::size_t>(scratch[static_cast<std::size_t>(r * tiles.cols + c)]++)] = i;
  }
}

void bin_range(const std::vector<MeshTri>& tris, int begin, int end, const Rect& region,
               const MeshTiles& tiles, double reach, MeshBins& out) {
  const auto n = static_cast<std::size_t>(tiles.count());
  out.first.assign(n + 1, 0);
  const long long R = reach_fixed(reach);
  int c0, c1, r0, r1;
  for (int i = begin; i < end; ++i) {
    if (!tile_range(tris[static_cast<std::size_t>(i)], region, tiles, R, c0, c1, r0, r1)) continue;
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c) ++out.first[static_cast<std::size_t>(r * tiles.cols + c) + 1];
  }
  for (std::size_t k = 0; k < n; ++k) out.first[k + 1] += out.first[k];
  out.list.resize(static_cast<std::size_t>(out.first[n]));
  std::vector<int> next(out.first.begin(), out.first.end() - 1);
  for (int i = begin; i < end; ++i) {
    if (!tile_range(tris[static_cast<std::size_t>(i)], region, tiles, R, c0, c1, r0, r1)) continue;
    for (int r = r0; r <= r1; ++r)
      for (int c = c0; c <= c1; ++c)
        out.list[static_cast<std::size_t>(next[static_cast<std::size_t>(r * tiles.cols + c)]++)] = i;
  }
}

void pack_textures(const std::vector<const Texture*>& textures, std::vector<MeshTexture>& table,
                   std::vector<float>& texels) {
  table.clear();
  texels.clear();
  for (const Texture* t : textures) {
    if (t->width < 1 || t->height < 1 ||
        t->texels.size() != static_cast<std::size_t>(t->width) * static_cast<std::size_t>(t->height))
      throw InputError(t->path + ": a texture of " + std::to_string(t->width) + " x " + std::to_string(t->height) +
                       " texels with " + std::to_string(t->texels.size()) + " stored");
    if (texels.size() / 4 + t->texels.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw InputError(t->path + ": the scene's textures hold more than 2^31 texels");
    MeshTexture m{};
    m.offset = static_cast<int>(texels.size() / 4);
    m.width = t->width;
    m.height = t->height;
    m.wrap = (t->wrap_s == Wrap::Clamp ? 1 : 0) | (t->wrap_t == Wrap::Clamp ? 2 : 0);
    for (const auto& x : t->texels) texels.insert(texels.end(), x.begin(), x.end());
    table.push_back(m);
  }
  if (table.empty()) table.push_back(MeshTexture{0, 1, 1, 0});
  if (texels.empty()) texels.assign(4, 0.0f);
}

std::vector<std::array<float, 4>> mesh_reference_pass(
    const std::vector<ScreenTriangle>& triangles, const std::vector<const Texture*>& textures,
    const std::vector<SpatialSample>& pattern, const std::array<float, 3>& background,
    const Rect& region) {
  std::vector<MeshTri> tris;
  std::vector<MeshAttr> attrs;
  for (const ScreenTriangle& s : triangles) {
    MeshTri t;
    MeshAttr a;
    if (make_mesh_tri(s, t, a)) {
      tris.push_back(t);
      attrs.push_back(a);
    }
  }
  std::vector<int> list(tris.size());
  for (std::size_t i = 0; i < list.size(); ++i) list[i] = static_cast<int>(i);
  std::vector<MeshTexture> table;
  std::vector<float> texels;
  pack_textures(textures, table, texels);
  std::vector<float> pat;
  for (const SpatialSample& s : pattern)
    pat.insert(pat.end(), {static_cast<float>(s.dx), static_cast<float>(s.dy),
                           static_cast<float>(s.weight), 0.0f});
  const MrColor bg{background[0], background[1], background[2], 1.0f};
  std::vector<std::array<float, 4>> out(static_cast<std::size_t>(region.width) *
                                        static_cast<std::size_t>(region.height));
  for (int y = 0; y < region.height; ++y)
    for (int x = 0; x < region.width; ++x) {
      const MrColor c = mr_pixel(tris.data(), attrs.data(), list.data(), static_cast<int>(list.size()), pat.data(),
                                 static_cast<int>(pattern.size()), texels.data(), table.data(), bg,
                                 region.x + x, region.y + y);
      out[static_cast<std::size_t>(y) * static_cast<std::size_t>(region.width) + static_cast<std::size_t>(x)] =
          {c.r, c.g, c.b, c.a};
    }
  return out;
}

std::vector<int> mesh_sample_hits(const std::vector<ScreenTriangle>& triangles,
                                  const std::vector<std::array<int, 2>>& samples) {
  std::vector<MeshTri> tris;
  for (const ScreenTriangle& s : triangles) {
    MeshTri t;
    MeshAttr a;
    if (make_mesh_tri(s, t, a)) tris.push_back(t);
  }
  std::vector<int> hits;
  hits.reserve(samples.size());
  for (const auto& s : samples) {
    int n = 0;
    mr_long e[3];
    for (const MeshTri& t : tris) n += mr_inside(&t, s[0], s[1], e);
    hits.push_back(n);
  }
  return hits;
}

}  // namespace accumcl
