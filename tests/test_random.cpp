// Counter-based random numbers (Philox4x32-10) and Sobol' points.
#include "accumcl/random.hpp"
#include "accumcl/sobol.hpp"
#include "device_fixture.hpp"

#include <gtest/gtest.h>

// The independent Sobol' reference (Debian's libboost-dev, header-only).
#if __has_include(<boost/random/sobol.hpp>)
#include <boost/random/sobol.hpp>
#define ACCUMCL_HAVE_BOOST_SOBOL 1
#endif

#include <cmath>
#include <cstdint>
#include <set>
#include <vector>

namespace accumcl {
namespace {

// Random123 tests/kat_vectors, the three "philox4x32 10" lines:
// counter[4] key[2] -> result[4], all hex.
struct Kat {
  std::uint32_t ctr[4], key[2], out[4];
};
constexpr Kat kPhiloxKat[] = {
    {{0, 0, 0, 0}, {0, 0}, {0x6627e8d5, 0xe169c58d, 0xbc57ac4c, 0x9b00dbd8}},
    {{0xffffffff, 0xffffffff, 0xffffffff, 0xffffffff},
     {0xffffffff, 0xffffffff},
     {0x408f276d, 0x41c83b0e, 0xa20bc7c6, 0x6d5451fd}},
    {{0x243f6a88, 0x85a308d3, 0x13198a2e, 0x03707344},
     {0xa4093822, 0x299f31d0},
     {0xd16cfe09, 0x94fdcceb, 0x5001e420, 0x24126ea1}},
};

std::uint64_t seed_of(const Kat& k) { return (std::uint64_t{k.key[1]} << 32) | k.key[0]; }
std::int64_t frame_of(const Kat& k) {
  return static_cast<std::int64_t>((std::uint64_t{k.ctr[1]} << 32) | k.ctr[0]);
}

TEST(Philox, MatchesRandom123KnownAnswers) {
  for (const Kat& k : kPhiloxKat) {
    const auto w = philox_words(seed_of(k), frame_of(k), k.ctr[2], k.ctr[3]);
    for (int j = 0; j < 4; ++j) EXPECT_EQ(w[j], k.out[j]) << "word " << j;
  }
}

TEST(Philox, NegativeFramesAreTwosComplement) {
  // ctr = {0xffffffff, 0xffffffff, ...} is frame -1.
  const Kat& k = kPhiloxKat[1];
  EXPECT_EQ(frame_of(k), -1);
  EXPECT_EQ(philox_words(seed_of(k), -1, k.ctr[2], k.ctr[3])[0], k.out[0]);
}

TEST(Uniform01, IsTheTop53BitsOfTheFirstTwoWords) {
  for (std::uint32_t pass = 0; pass < 100; ++pass) {
    const auto w = philox_words(7, 3, pass, 1);
    const std::uint64_t bits = ((std::uint64_t{w[1]} << 32) | w[0]) >> 11;
    const double expected = std::ldexp(static_cast<double>(bits), -53);
    EXPECT_EQ(uniform01(7, 3, pass, 1), expected);
  }
}

TEST(Uniform01, IsUniformOnTheUnitInterval) {
  // 16 bins of 64000 draws: chi-square with 15 degrees of freedom; 40 is the
  // 0.9995 quantile, and the draws are fixed, so this cannot flake.
  const int n = 64000, bins = 16;
  std::vector<int> count(bins, 0);
  double sum = 0;
  for (int i = 0; i < n; ++i) {
    const double u = uniform01(12345, 0, static_cast<std::uint32_t>(i), 0);
    ASSERT_GE(u, 0.0);
    ASSERT_LT(u, 1.0);
    sum += u;
    ++count[static_cast<int>(u * bins)];
  }
  double chi2 = 0;
  for (int c : count) chi2 += (c - n / bins) * (c - n / bins) / double(n / bins);
  EXPECT_LT(chi2, 40.0);
  EXPECT_NEAR(sum / n, 0.5, 4 * std::sqrt(1.0 / 12 / n));
}

TEST(Uniform01, EveryKeyComponentChangesTheValue) {
  const double base = uniform01(1, 2, 3, 4);
  EXPECT_NE(uniform01(2, 2, 3, 4), base);
  EXPECT_NE(uniform01(1ull << 40 | 1, 2, 3, 4), base);  // the seed's high word counts
  EXPECT_NE(uniform01(1, 3, 3, 4), base);
  EXPECT_NE(uniform01(1, 2 + (1ll << 33), 3, 4), base);  // the frame's high word counts
  EXPECT_NE(uniform01(1, 2, 4, 4), base);
  EXPECT_NE(uniform01(1, 2, 3, 5), base);
  EXPECT_EQ(uniform01(1, 2, 3, 4), base);
}

// The kernel side: Random123's philox4x32 compiled by PoCL gives the host's words.
class PhiloxOnDevice : public testing::DeviceTest {};

TEST_F(PhiloxOnDevice, EqualsHostBitForBit) {
  const char* src = R"CLC(
    #include <Random123/philox.h>
    __kernel void draw(ulong seed, long frame, uint dim, __global uint4* out) {
      const uint pass = (uint)get_global_id(0);
      const ulong f = (ulong)frame;
      philox4x32_key_t k = {{(uint)seed, (uint)(seed >> 32)}};
      philox4x32_ctr_t c = {{(uint)f, (uint)(f >> 32), pass, dim}};
      philox4x32_ctr_t r = philox4x32(c, k);
      out[pass] = (uint4)(r.v[0], r.v[1], r.v[2], r.v[3]);
    })CLC";
  cl::Program program = device().build_source(src, "-I" ACCUMCL_RANDOM123_INCLUDE_DIR);
  cl::Kernel kernel(program, "draw");
  const std::size_t n = 4096;
  cl::Buffer out(device().context(), CL_MEM_WRITE_ONLY, n * sizeof(cl_uint4));
  struct Key {
    std::uint64_t seed;
    std::int64_t frame;
    std::uint32_t dim;
  };
  for (const Key& key : {Key{0, 0, 0}, Key{0x0123456789abcdefull, -7, 2},
                         Key{42, (1ll << 40) + 5, 0xffffffffu}}) {
    kernel.setArg(0, static_cast<cl_ulong>(key.seed));
    kernel.setArg(1, static_cast<cl_long>(key.frame));
    kernel.setArg(2, static_cast<cl_uint>(key.dim));
    kernel.setArg(3, out);
    device().queue().enqueueNDRangeKernel(kernel, cl::NullRange, cl::NDRange(n));
    std::vector<cl_uint4> got(n);
    device().queue().enqueueReadBuffer(out, CL_TRUE, 0, n * sizeof(cl_uint4), got.data());
    for (std::uint32_t pass = 0; pass < n; ++pass) {
      const auto w = philox_words(key.seed, key.frame, pass, key.dim);
      for (int j = 0; j < 4; ++j)
        ASSERT_EQ(got[pass].s[j], w[j]) << "seed " << key.seed << " frame " << key.frame
                                        << " pass " << pass << " word " << j;
    }
  }
}

// --- Sobol' ---------------------------------------------------------------

[[maybe_unused]] std::uint32_t gray(std::uint32_t i) { return i ^ (i >> 1); }

TEST(Sobol, MatchesBoostBitForBit) {
#ifndef ACCUMCL_HAVE_BOOST_SOBOL
  GTEST_SKIP() << "boost/random/sobol.hpp not installed (apt-get install libboost-dev)";
#else
  // boost::random::sobol uses the same Joe–Kuo table but Gray-code order and
  // skips the point 0: its n-th point (n from 0) is our point gray(n + 1).
  boost::random::sobol_engine<std::uint32_t, 32> boost_sobol(kSobolDimensions);
  for (std::uint32_t n = 0; n < 70000; ++n)
    for (int d = 0; d < kSobolDimensions; ++d)
      ASSERT_EQ(sobol_bits(gray(n + 1), d), boost_sobol()) << "point " << n << " dim " << d;
  EXPECT_EQ(sobol_bits(0, 0), 0u);
#endif
}

TEST(Sobol, FirstPointsAreTheKnownOnes) {
  // Dimension 0 is van der Corput. Dimension 1 (x + 1, m_1 = 1, so
  // m_k = 3 m_{k-1} carry-less: 1, 3, 5) has v = 0.1, 0.11, 0.101 in binary,
  // and point i is the XOR of the v_k of its set bits.
  const double vdc[] = {0, 0.5, 0.25, 0.75, 0.125, 0.625, 0.375, 0.875};
  const double d1[] = {0, 0.5, 0.75, 0.25, 0.625, 0.125, 0.375, 0.875};
  for (std::uint32_t i = 0; i < 8; ++i) {
    EXPECT_EQ(std::ldexp(sobol_bits(i, 0), -32), vdc[i]);
    EXPECT_EQ(std::ldexp(sobol_bits(i, 1), -32), d1[i]);
  }
  EXPECT_THROW(sobol_bits(0, kSobolDimensions), std::out_of_range);
}

// Each of the 2^k elementary intervals [a 2^-p, (a+1) 2^-p) x [b 2^-q, (b+1) 2^-q),
// p + q = k, holds exactly one of the first 2^k points.
template <class Point>
void expect_02_net(int k, Point point, const char* what) {
  const std::uint32_t n = 1u << k;
  for (int p = 0; p <= k; ++p) {
    const int q = k - p;
    std::vector<int> count(n, 0);
    for (std::uint32_t i = 0; i < n; ++i) {
      const auto [x, y] = point(i);
      ASSERT_GE(x, 0.0);
      ASSERT_LT(x, 1.0);
      ASSERT_GE(y, 0.0);
      ASSERT_LT(y, 1.0);
      const auto a = static_cast<std::uint32_t>(std::ldexp(x, p));
      const auto b = static_cast<std::uint32_t>(std::ldexp(y, q));
      ++count[(a << q) | b];
    }
    for (std::uint32_t c = 0; c < n; ++c)
      ASSERT_EQ(count[c], 1) << what << ": k " << k << ", intervals 2^-" << p << " x 2^-" << q;
  }
}

// Each interval [a 2^-k, (a+1) 2^-k) holds one of the first 2^k points.
template <class Coord>
void expect_01_net(int k, Coord coord, const char* what) {
  const std::uint32_t n = 1u << k;
  std::vector<int> count(n, 0);
  for (std::uint32_t i = 0; i < n; ++i) {
    const double x = coord(i);
    ASSERT_GE(x, 0.0);
    ASSERT_LT(x, 1.0);
    ++count[static_cast<std::uint32_t>(std::ldexp(x, k))];
  }
  for (std::uint32_t c = 0; c < n; ++c) ASSERT_EQ(count[c], 1) << what << ": k " << k;
}

TEST(Sobol, FirstTwoDimensionsAreA02NetForEveryPowerOfTwo) {
  for (int k : {0, 1, 2, 3, 5, 8, 11, 14}) {
    expect_02_net(k, [](std::uint32_t i) {
      return std::pair{std::ldexp(sobol_bits(i, 0), -32), std::ldexp(sobol_bits(i, 1), -32)};
    }, "unscrambled");
    for (std::uint64_t seed : {1ull, 0x9e3779b97f4a7c15ull}) {
      expect_02_net(k, [seed](std::uint32_t i) {
        return std::pair{sobol_owen(i, 0, seed), sobol_owen(i, 1, seed * 3 + 1)};
      }, "owen");
      expect_02_net(k, [seed](std::uint32_t i) {
        return std::pair{sobol_shift(i, 0, seed), sobol_shift(i, 1, ~seed)};
      }, "shift");
    }
  }
}

TEST(Sobol, EveryDimensionIsStratifiedIn1D) {
  for (int d = 0; d < kSobolDimensions; ++d)
    for (int k : {0, 1, 4, 7, 12}) {
      expect_01_net(k, [d](std::uint32_t i) { return std::ldexp(sobol_bits(i, d), -32); },
                    "unscrambled");
      expect_01_net(k, [d](std::uint32_t i) { return sobol_owen(i, d, 77 + d); }, "owen");
      expect_01_net(k, [d](std::uint32_t i) { return sobol_shift(i, d, 0xabcdef12345ull * (d + 1)); },
                    "shift");
    }
}

TEST(Sobol, DigitalShiftIsAnXor) {
  const std::uint64_t shift = 0x1f2e3d4c5b6a7988ull;
  for (std::uint32_t i = 0; i < 64; ++i) {
    const std::uint64_t expected = ((std::uint64_t{sobol_bits(i, 2)} << 21) ^ shift) & ((1ull << 53) - 1);
    EXPECT_EQ(sobol_shift(i, 2, shift), std::ldexp(static_cast<double>(expected), -53));
  }
}

TEST(OwenScramble, IsNestedAndABijection) {
  // Points that share their top m digits still share m digits after
  // scrambling, and distinct points stay distinct.
  const std::uint64_t seed = 0x243f6a8885a308d3ull;
  std::set<std::uint32_t> seen;
  for (std::uint32_t a = 0; a < 4096; ++a) {
    const std::uint32_t x = a * 0x9e3779b9u;
    seen.insert(owen_scramble(x, seed));
    for (int m : {1, 5, 17, 31}) {
      const std::uint32_t low = ~0u >> m;
      const std::uint32_t y = (x & ~low) | ((x * 2654435761u) & low);  // same top m digits
      EXPECT_EQ(owen_scramble(x, seed) >> (32 - m), owen_scramble(y, seed) >> (32 - m));
    }
  }
  EXPECT_EQ(seen.size(), 4096u);
}

TEST(OwenScramble, SendsAPointUniformlyOverSeeds) {
  // The scrambled image of one point over 32768 seeds: its top 4 digits are
  // uniform (chi-square, 15 degrees of freedom, 0.9995 quantile 40), and
  // digits below the top depend on the seed too.
  const int n = 32768, bins = 16;
  std::vector<int> count(bins, 0);
  int low_digit_set = 0;
  for (int s = 0; s < n; ++s) {
    const std::uint32_t v = owen_scramble(0x80000000u, static_cast<std::uint64_t>(s) * 0x9e3779b97f4a7c15ull);
    ++count[v >> 28];
    low_digit_set += (v >> 3) & 1;
  }
  double chi2 = 0;
  for (int c : count) chi2 += (c - n / bins) * (c - n / bins) / double(n / bins);
  EXPECT_LT(chi2, 40.0);
  EXPECT_NEAR(low_digit_set, n / 2, 4 * std::sqrt(n / 4.0));
}

}  // namespace
}  // namespace accumcl
