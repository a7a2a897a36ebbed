#include "accumcl/tile_bounds.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <variant>

namespace accumcl {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTwoPi = 6.283185307179586476925286766559;

// The range of q(t) = c0 + c1 t + c2 t^2 / 2 over [t0, t1]: its ends and,
// where the parabola turns inside, its vertex.
void quadratic_range(double c0, double c1, double c2, double t0, double t1, double& lo,
                     double& hi) {
  auto q = [&](double t) { return c0 + c1 * t + 0.5 * c2 * t * t; };
  lo = std::min(q(t0), q(t1));
  hi = std::max(q(t0), q(t1));
  if (c2 != 0) {
    const double tv = -c1 / c2;
    if (tv > t0 && tv < t1) {
      lo = std::min(lo, q(tv));
      hi = std::max(hi, q(tv));
    }
  }
}

Box local_bounds(const SceneObject& o) {
  return std::visit([](const auto& shape) { return shape.bounds(); }, o.shape);
}

// The kernels compute positions, offsets and rotations in fp32: a sample's
// coordinates and an object's are each off by a few ulps of their magnitude.
// One pixel plus 2^-16 of the largest coordinate covers that many times over.
double fp32_margin(const Box& b, double reach) {
  const double m = std::max({std::fabs(b.x0), std::fabs(b.x1), std::fabs(b.y0), std::fabs(b.y1)});
  return 1.0 + (m + reach) * 0x1p-16;
}

}  // namespace

bool is_still(const SceneObject& o) {
  const Motion& m = o.motion;
  return m.velocity.x == 0 && m.velocity.y == 0 && m.acceleration.x == 0 &&
         m.acceleration.y == 0 && m.angular_velocity == 0 && m.angular_acceleration == 0;
}

Box swept_bounds(const SceneObject& o, double t0, double t1) {
  const Box local = local_bounds(o);
  if (local.unbounded) return local;
  if (t1 < t0) std::swap(t0, t1);
  const Motion& m = o.motion;
  double px0, px1, py0, py1, a0, a1;
  quadratic_range(o.position.x, m.velocity.x, m.acceleration.x, t0, t1, px0, px1);
  quadratic_range(o.position.y, m.velocity.y, m.acceleration.y, t0, t1, py0, py1);
  quadratic_range(o.angle, m.angular_velocity, m.angular_acceleration, t0, t1, a0, a1);
  const double cx[2] = {local.x0, local.x1}, cy[2] = {local.y0, local.y1};
  Box off{kInf, kInf, -kInf, -kInf};
  if (a0 == a1) {
    // One angle: the box of the local box's corners turned by it (local =
    // R(-angle) * world offset in the kernels, so world offset = R(angle) * local).
    const double c = std::cos(kTwoPi * a0), s = std::sin(kTwoPi * a0);
    for (double x : cx)
      for (double y : cy) {
        const double wx = x * c - y * s, wy = x * s + y * c;
        off.x0 = std::min(off.x0, wx), off.x1 = std::max(off.x1, wx);
        off.y0 = std::min(off.y0, wy), off.y1 = std::max(off.y1, wy);
      }
  } else {
    // Turning: every angle, so the disc of the farthest corner.
    double r = 0;
    for (double x : cx)
      for (double y : cy) r = std::max(r, std::hypot(x, y));
    off = {-r, -r, r, r};
  }
  return {px0 + off.x0, py0 + off.y0, px1 + off.x1, py1 + off.y1};
}

Rect TileBounds::rect(int k) const {
  const int x0 = (k % cols) * tile_size, y0 = (k / cols) * tile_size;
  return {region.x + x0, region.y + y0, std::min(tile_size, region.width - x0),
          std::min(tile_size, region.height - y0)};
}

std::int64_t TileBounds::pixels(int k) const {
  const Rect r = rect(k);
  return std::int64_t(r.width) * r.height;
}

TileBounds plan_tile_bounds(const Scene& scene, std::int64_t frame,
                            std::span<const Pass> passes, double reach) {
  return plan_tile_bounds(scene, frame, passes, reach, Rect{0, 0, scene.width, scene.height}, 0.0);
}

namespace {

// The pass times sorted, their hull, and the passes' pixel offsets: the
// largest, and whether every pass has the same one (in fp32, as the kernels
// see them).
struct PassTimes {
  std::vector<double> times;
  double tmin = 0, tmax = 0;
  double offset_reach = 0;
  bool one_offset = true;

  explicit PassTimes(std::span<const Pass> passes) {
    for (const Pass& p : passes) {
      times.push_back(p.t);
      offset_reach = std::max({offset_reach, std::fabs(p.dx), std::fabs(p.dy)});
      one_offset = one_offset && static_cast<float>(p.dx) == static_cast<float>(passes[0].dx) &&
                   static_cast<float>(p.dy) == static_cast<float>(passes[0].dy);
    }
    std::sort(times.begin(), times.end());
    tmin = times.empty() ? 0 : times.front();
    tmax = times.empty() ? 0 : times.back();
  }
  bool any_in(double lo, double hi) const {
    const auto it = std::lower_bound(times.begin(), times.end(), lo);
    return it != times.end() && *it <= hi;
  }
};

// A rolling shutter evaluates frame row y at each pass's time plus shift(y);
// tile row tr's rows see shifts in [lo[tr], hi[tr]], and the objects are
// evaluated at times in [tmin + lo_all, tmax + hi_all].
struct RowShifts {
  std::vector<double> lo, hi;
  double lo_all = 0, hi_all = 0;

  RowShifts(const TileBounds& tb, int scene_height, double rolling_shutter)
      : lo(static_cast<std::size_t>(tb.rows), 0.0), hi(lo) {
    if (rolling_shutter == 0) return;
    auto shift = [&](int y) { return rolling_shutter_shift(rolling_shutter, y, scene_height); };
    lo_all = kInf, hi_all = -kInf;
    for (int tr = 0; tr < tb.rows; ++tr) {
      const int y0 = tb.region.y + tr * tb.tile_size;
      const int y1 = std::min(y0 + tb.tile_size, tb.region.y + tb.region.height) - 1;
      const auto ts = static_cast<std::size_t>(tr);
      lo[ts] = std::min(shift(y0), shift(y1));
      hi[ts] = std::max(shift(y0), shift(y1));
      lo_all = std::min(lo_all, lo[ts]);
      hi_all = std::max(hi_all, hi[ts]);
    }
  }
};

// Calls f(tile) for every tile whose samples a world box can reach within r
// (the box in frame coordinates, the tiles from the region's corner).
template <class F>
void for_tiles(const TileBounds& tb, const Box& b, double r, F&& f) {
  const double ox = tb.region.x, oy = tb.region.y, ts = tb.tile_size;
  const double m = r + fp32_margin(b, r);
  const double x0 = std::floor((b.x0 - m - ox) / ts), x1 = std::floor((b.x1 + m - ox) / ts);
  const double y0 = std::floor((b.y0 - m - oy) / ts), y1 = std::floor((b.y1 + m - oy) / ts);
  if (!(x1 >= 0 && y1 >= 0 && x0 < tb.cols && y0 < tb.rows)) return;
  const int c0 = static_cast<int>(std::max(x0, 0.0)), c1 = static_cast<int>(std::min(x1, tb.cols - 1.0));
  const int r0 = static_cast<int>(std::max(y0, 0.0)), r1 = static_cast<int>(std::min(y1, tb.rows - 1.0));
  for (int row = r0; row <= r1; ++row)
    for (int col = c0; col <= c1; ++col) f(row * tb.cols + col);
}

// Per object, the tiles it can touch and when, ascending by tile (the
// entry's `object` holds the tile until gather() puts them in place).
std::vector<std::vector<TileEntry>> object_hits(const Scene& scene, const TileBounds& tb, double frame,
                                                const PassTimes& pt, const RowShifts& sh, double r,
                                                bool rolling) {
  const int tiles = tb.tiles();
  const auto ntiles = static_cast<std::size_t>(tiles);
  const double emin = pt.tmin + sh.lo_all, emax = pt.tmax + sh.hi_all;
  std::vector<std::vector<TileEntry>> hits(scene.objects.size());
  std::vector<double> lo(ntiles, kInf), hi(ntiles, -kInf);
  std::vector<std::int32_t> touched;
  // 64 steps, or one per pass when there are fewer (a rolling shutter spreads
  // the evaluation times even for one pass).
  const int steps = emax <= emin ? 1
                    : rolling    ? 64
                                 : static_cast<int>(std::min<std::size_t>(pt.times.size(), 64));
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& o = scene.objects[i];
    std::vector<TileEntry>& h = hits[i];
    const bool still = is_still(o);
    const Box whole = swept_bounds(o, frame + emin, frame + emax);
    if (whole.unbounded) {
      h.reserve(ntiles);
      for (std::int32_t k = 0; k < tiles; ++k) h.push_back({k, still ? -kInf : pt.tmin, still ? kInf : pt.tmax});
      continue;
    }
    if (still) {
      for_tiles(tb, whole, r, [&](int k) { h.push_back({k, -kInf, kInf}); });
      continue;
    }
    // Steps [a, b] of the evaluation times; a tile's interval is the hull of
    // the pass times whose rows of the tile fall in a step whose swept box
    // reaches it (the steps themselves without a rolling shutter).
    touched.clear();
    for (int s = 0; s < steps; ++s) {
      const double a = s == 0 ? emin : emin + (emax - emin) * s / steps;
      const double b = s + 1 == steps ? emax : emin + (emax - emin) * (s + 1) / steps;
      for_tiles(tb, swept_bounds(o, frame + a, frame + b), r, [&](int k) {
        const auto ks = static_cast<std::size_t>(k);
        const auto tr = static_cast<std::size_t>(k / tb.cols);
        if (lo[ks] == kInf) touched.push_back(k);
        lo[ks] = std::min(lo[ks], a - sh.hi[tr]);
        hi[ks] = std::max(hi[ks], b - sh.lo[tr]);
      });
    }
    std::sort(touched.begin(), touched.end());
    for (std::int32_t k : touched) {
      const auto ks = static_cast<std::size_t>(k);
      if (pt.any_in(lo[ks], hi[ks])) h.push_back({k, lo[ks], hi[ks]});
      lo[ks] = kInf;
      hi[ks] = -kInf;
    }
  }
  return hits;
}

// The hits gathered per tile in scene order (tb.first, tb.entries); the
// number of objects of each tile.
std::vector<std::int32_t> gather(TileBounds& tb, const std::vector<std::vector<TileEntry>>& hits) {
  const auto ntiles = static_cast<std::size_t>(tb.tiles());
  std::vector<std::int32_t> count(ntiles, 0);
  for (const auto& h : hits)
    for (const TileEntry& e : h) ++count[static_cast<std::size_t>(e.object)];
  tb.first.assign(ntiles + 1, 0);
  for (std::size_t k = 0; k < ntiles; ++k) tb.first[k + 1] = tb.first[k] + count[k];
  tb.entries.resize(static_cast<std::size_t>(tb.first[ntiles]));
  std::vector<std::int32_t> next(tb.first.begin(), tb.first.end() - 1);
  for (std::size_t i = 0; i < hits.size(); ++i)
    for (const TileEntry& e : hits[i])
      tb.entries[static_cast<std::size_t>(next[static_cast<std::size_t>(e.object)]++)] = {
          static_cast<std::int32_t>(i), e.lo, e.hi};
  return count;
}

// Still and active tiles, and whether culling leaves anything out.
void classify(TileBounds& tb, const Scene& scene, const PassTimes& pt, const std::vector<std::int32_t>& count) {
  const auto nobj = static_cast<std::int32_t>(scene.objects.size());
  tb.still.assign(static_cast<std::size_t>(tb.tiles()), 0);
  bool culls_nothing = true;
  for (std::int32_t k = 0; k < tb.tiles(); ++k) {
    const auto ks = static_cast<std::size_t>(k);
    bool moving = false;
    for (std::int32_t j = tb.first[ks]; j < tb.first[ks + 1]; ++j) {
      const TileEntry& e = tb.entries[static_cast<std::size_t>(j)];
      if (!is_still(scene.objects[static_cast<std::size_t>(e.object)])) moving = true;
      if (!(e.lo <= pt.tmin && e.hi >= pt.tmax)) culls_nothing = false;
    }
    const bool empty = tb.first[ks] == tb.first[ks + 1];
    if (count[ks] != nobj) culls_nothing = false;
    const bool still = !moving && (pt.one_offset || empty);
    tb.still[ks] = still ? 1 : 0;
    if (still) {
      tb.still_tiles.push_back(k);
      culls_nothing = false;
    } else {
      tb.active_tiles.push_back(k);
    }
  }
  tb.culls_nothing = culls_nothing;
}

}  // namespace

TileBounds plan_tile_bounds(const Scene& scene, std::int64_t frame,
                            std::span<const Pass> passes, double reach, const Rect& region,
                            double rolling_shutter, int tile_size) {
  TileBounds tb;
  tb.tile_size = tile_size;
  tb.region = region;
  tb.cols = (region.width + tile_size - 1) / tile_size;
  tb.rows = (region.height + tile_size - 1) / tile_size;
  const PassTimes pt(passes);
  const RowShifts sh(tb, scene.height, rolling_shutter);
  const auto hits = object_hits(scene, tb, static_cast<double>(frame), pt, sh, reach + pt.offset_reach,
                                rolling_shutter != 0);
  classify(tb, scene, pt, gather(tb, hits));
  return tb;
}

}  // namespace accumcl
