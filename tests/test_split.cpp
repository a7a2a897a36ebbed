// --split passes in the library (docs/cluster.md): a frame's schedule cut
// into blocks, each accumulated alone, then added up (add_accum_raw) and
// RETURNed. snorm16 with --overflow wrap gives render()'s bits for any
// number of blocks; fp32 and fp64 stay within the recursive-summation bound
// the docs state; the formats and hardware that cannot be split are refused.
// The same under mpirun: tests/mpi/test_mpi.cpp.
#include "scene_builder.hpp"
#include "accumcl/accum_buffer.hpp"
#include "accumcl/error.hpp"
#include "accumcl/renderer.hpp"
#include "device_fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <vector>

namespace accumcl {
namespace {

using testing::DeviceTest;

// White slats (colour 1) moving slowly: their inner pixels stay white through
// the shutter, where a weighted Catmull-Rom running sum exceeds 1.
Scene fence_scene(double speed = 3.5) {
  return testing::scene(64, 24, {testing::fence(16, 0.5, {}, testing::velocity(speed, 0))});
}

RenderOptions options(const char* filter, std::int64_t n, AccumFormat accum, ColorFormat color) {
  RenderOptions o;
  o.filter = parse_filter(filter);
  o.schedule.samples = n;
  o.schedule.points = PointSet::Jitter;
  o.schedule.seed = 5;
  o.spatial_samples = 4;
  o.accum.accum = accum;
  o.accum.color = color;
  return o;
}

Image split_render(Renderer& r, std::int64_t frame, int parts) {
  std::vector<std::vector<std::uint8_t>> blocks;
  for (int p = 0; p < parts; ++p) blocks.push_back(r.accumulate_part(frame, p, parts));
  return r.return_parts(blocks);
}

// gamma_k = k u / (1 - k u), the bound of k rounded additions (Higham, 2002, sec. 3.1).
double gamma(double k, double u) { return k * u / (1 - k * u); }

TEST(AccumSplit, Snorm16PartsAddModulo2To16) {
  AccumConfig c{2, 1, 1, ColorFormat::Fp32, AccumFormat::Snorm16, Overflow::Wrap};
  auto raw = [](std::int16_t a, std::int16_t b) {
    std::vector<std::uint8_t> v(4);
    std::memcpy(v.data(), &a, 2);
    std::memcpy(v.data() + 2, &b, 2);
    return v;
  };
  std::vector<std::uint8_t> sum = raw(30000, -30000);
  add_accum_raw(c, sum, raw(10000, -10000));
  std::int16_t got[2];
  std::memcpy(got, sum.data(), 4);
  EXPECT_EQ(got[0], 40000 - 65536);
  EXPECT_EQ(got[1], -40000 + 65536);
}

TEST(AccumSplit, RefusesWhatCannotBeAddedUp) {
  AccumConfig c{2, 1, 1};
  c.accum = AccumFormat::Snorm16;
  c.overflow = Overflow::Saturate;
  EXPECT_THROW(check_accum_split(c), InputError);
  for (AccumFormat f : {AccumFormat::Fp16, AccumFormat::Fp32c}) {
    c.accum = f;
    EXPECT_THROW(check_accum_split(c), InputError);
  }
  for (AccumFormat f : {AccumFormat::Fp32, AccumFormat::Fp64}) {
    c.accum = f;
    EXPECT_NO_THROW(check_accum_split(c));
  }
}

class Split : public DeviceTest {};

// A weighted Catmull-Rom schedule: its running sum leaves the int16 range
// on white pixels and wraps, and the blocks' sums wrap differently; modulo
// 2^16 they agree. Both colour formats, both paths, 1 to 5 blocks, and more
// blocks than passes.
TEST_F(Split, Snorm16WrapEqualsOneBufferBitForBit) {
  for (ColorFormat color : {ColorFormat::Unorm8, ColorFormat::Fp32})
    for (bool fused : {false, true}) {
      RenderOptions o = options("catmull-rom", 24, AccumFormat::Snorm16, color);
      o.schedule.points = PointSet::Grid;
      o.fused = fused;
      Renderer r(device(), fence_scene(0.2), o);
      const Image want = r.render(2);
      o.accum.overflow = Overflow::Saturate;
      Renderer saturating(device(), fence_scene(0.2), o);
      ASSERT_NE(saturating.render(2).pixels, want.pixels) << "the running sum must wrap somewhere";
      for (int parts : {1, 2, 3, 5, 31})
        EXPECT_EQ(split_render(r, 2, parts).pixels, want.pixels)
            << parts << " parts, " << to_string(color) << (fused ? ", fused" : "");
    }
}

// fp32 and fp64: the products w_i c_i are the same in both, only the order of
// the additions differs. One buffer rounds N - 1 additions, R blocks of at
// most ceil(N/R) passes and the sum of the blocks at most ceil(N/R) + R - 2
// per term, so |split - one| <= (gamma_{N-1} + gamma_{ceil(N/R)+R-2}) sum|x_i|
// with sum|x_i| <= (1 + u) sum|w_i| max c; a box schedule has sum|w_i| = 1
// and the colours lie in [0, 1] up to the spatial weights' rounding
// (max c <= 1 + 2^-16, generously). fp64 then rounds to float once more.
TEST_F(Split, FloatFormatsWithinTheSummationBound) {
  const std::int64_t n = 96;
  for (AccumFormat f : {AccumFormat::Fp32, AccumFormat::Fp64}) {
    Renderer r(device(), fence_scene(), options("box", n, f, ColorFormat::Fp32));
    const Image want = r.render(1);
    const double u = f == AccumFormat::Fp32 ? std::ldexp(1.0, -24) : std::ldexp(1.0, -53);
    for (int parts : {2, 3, 7}) {
      const Image got = split_render(r, 1, parts);
      const double blocks = std::ceil(double(n) / parts) + parts - 2;
      const double terms = (1 + u) * (1 + std::ldexp(1.0, -16));
      const double bound = (gamma(double(n - 1), u) + gamma(blocks, u)) * terms;
      ASSERT_EQ(got.pixels.size(), want.pixels.size());
      double worst = 0;
      for (std::size_t i = 0; i < got.pixels.size(); ++i) {
        const double a = got.pixels[i], b = want.pixels[i];
        const double allowed =
            bound + (f == AccumFormat::Fp64 ? std::ldexp(1.0, -24) * (std::fabs(a) + std::fabs(b)) : 0.0);
        worst = std::max(worst, std::fabs(a - b) / allowed);
      }
      EXPECT_LE(worst, 1.0) << to_string(f) << ", " << parts << " parts";
      // The same blocks, the same bits.
      EXPECT_EQ(split_render(r, 1, parts).pixels, got.pixels) << to_string(f) << ", " << parts;
    }
  }
}

TEST_F(Split, RefusesExactIntegrationAndTheTBuffer) {
  RenderOptions o = options("box", 4, AccumFormat::Fp32, ColorFormat::Unorm8);
  o.hardware = parse_hardware("tbuffer:4");
  o.schedule.weighting = Weighting::Importance;
  Renderer t(device(), fence_scene(), o);
  EXPECT_THROW(t.check_split(), InputError);
  RenderOptions e = options("box", 4, AccumFormat::Fp32, ColorFormat::Fp32);
  e.integrate = Integrate::Exact;
  Renderer x(device(), fence_scene(), e);
  EXPECT_THROW(x.check_split(), InputError);
}

}  // namespace
}  // namespace accumcl
