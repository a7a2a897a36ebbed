// Numerical behaviour of every accumulation format at the extremes, against
// an exact sum and against the bounds derived in docs/precision.md.
//
// N subframes of weight w = fl(1/N) are accumulated (CLEAR 0, N x ACCUM w)
// with a constant colour and with random 8-bit colours. The exact value is
// S = sum w*c_i of the float inputs, computed in fixed point with 2^-110
// resolution in __int128 (each product of two floats is exact there).
// N = 1e2 and 1e4 run on the device and are required to equal the C++
// reference bit for bit; the error study then uses the reference for every N
// (the 1e6 case on a 4x4 image, so it stays fast).
// Writes the table to $ACCUMCL_TEST_TMP/precision.csv for docs/precision.md.
#include "accumcl/accum_buffer.hpp"
#include "device_fixture.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>

namespace accumcl {
namespace {

using testing::shared_device;

// Exact sum of products of floats: fixed point, 2^-110 per unit.
class ExactSum {
 public:
  static constexpr int kShift = 110;
  void add(double x) {  // x must be a multiple of 2^-110 with |x| < 2^16
    const double scaled = std::ldexp(x, kShift);
    ASSERT_EQ(scaled, std::floor(scaled)) << x << " is not a multiple of 2^-110";
    ASSERT_LT(std::fabs(x), 65536.0);
    sum_ += static_cast<__int128>(scaled);
  }
  long double value() const { return std::ldexp(static_cast<long double>(sum_), -kShift); }

 private:
  __int128 sum_ = 0;
};

constexpr double kU32 = 0x1p-24, kU64 = 0x1p-53, kU16 = 0x1p-11;

struct Case {
  AccumFormat format;
  long n;
  bool random;  // random 8-bit colours, else the constant 0.7
};

struct Outcome {
  std::vector<double> got;        // download_accum()
  std::vector<long double> exact; // S per element
  std::vector<float> constant_p;  // fl(w*c) for the constant case
};

int side_for(long n) { return n >= 1000000 ? 4 : 16; }

// Runs the case on the reference (and, if `dev`, on the device too, requiring equality).
Outcome run_case(const Case& c, AccumBuffer* dev) {
  const int side = side_for(c.n);
  AccumConfig cfg;
  cfg.width = side;
  cfg.height = side;
  cfg.channels = 1;
  cfg.accum = c.format;
  ReferenceAccumBuffer ref(cfg);
  const float w = 1.0f / static_cast<float>(c.n);
  const std::size_t n_el = static_cast<std::size_t>(side) * side;
  std::vector<ExactSum> exact(n_el);
  std::mt19937 rng(static_cast<unsigned>(c.n) + (c.random ? 1u : 0u));
  Image im(side, side, 1, 0.7f);
  ref.clear(0.0f);
  ref.upload_color(im);
  if (dev) {
    dev->clear(0.0f);
    dev->upload_color(im);
  }
  for (long k = 0; k < c.n; ++k) {
    if (c.random) {
      for (float& p : im.pixels) p = unorm8_to_float(static_cast<std::uint8_t>(rng() & 0xff));
      ref.upload_color(im);
      if (dev) dev->upload_color(im);
    }
    ref.accum(w);
    if (dev) dev->accum(w);
    for (std::size_t i = 0; i < n_el; ++i) exact[i].add(static_cast<double>(w) * im.pixels[i]);
  }
  Outcome o;
  o.got = ref.download_accum();
  if (dev) {
    const auto raw = dev->download_accum_raw();
    EXPECT_EQ(raw, ref.download_accum_raw()) << to_string(c.format) << " N=" << c.n << ": device differs from the reference";
  }
  for (auto& e : exact) o.exact.push_back(e.value());
  return o;
}

// The bound of docs/precision.md for N terms of total magnitude T (all terms >= 0).
double bound(AccumFormat f, long n, long double t) {
  const double N = static_cast<double>(n);
  const double T = static_cast<double>(t);
  switch (f) {
    case AccumFormat::Fp32: return N * kU32 / (1 - N * kU32) * T;
    case AccumFormat::Fp64: return N * kU64 / (1 - N * kU64) * T;
    case AccumFormat::Fp32c: return 1.01 * (3 * N + 2) * kU32 * kU32 * T + kU64 * T;
    case AccumFormat::Fp16: {
      const double u = kU16 + 2 * kU32 * (1 + kU16);
      return N * u < 1 ? N * u / (1 - N * u) * T : T;  // beyond N*u = 1 only 0 <= result <= ... holds
    }
    case AccumFormat::Snorm16: {
      // A pass adds trunc(q) LSBs, q = fl(c * fl(w * 32767)) >= 0: it loses
      // q - trunc(q), less than one LSB and never more than q itself, and
      // the q add up to at most 32767 * T * (1 + u)^2 (two float roundings).
      // So the shortfall is at most min(N, 32767 T (1 + u)^2) LSBs: below
      // N/32767 where the passes add something, and never beyond the sum
      // itself (where every pass truncates to 0 the result is 0, an error of
      // T, not N/32767 = 30.5 at N = 1e6). Plus the roundings, (2u + u^2) T,
      // and acc/32767 in double.
      const double r = (1 + kU32) * (1 + kU32);
      return std::min(N / 32767.0, r * T) + (r - 1) * T + kU64 * T;
    }
  }
  return 0;
}

const std::vector<AccumFormat> kFormats = {AccumFormat::Fp32, AccumFormat::Fp64, AccumFormat::Fp32c,
                                           AccumFormat::Fp16, AccumFormat::Snorm16};

struct Row {
  std::string format;
  long n;
  bool random;
  double max_error, bound;
};

std::vector<Row>& table() {
  static std::vector<Row> rows;
  return rows;
}

TEST(Precision, ErrorVersusNWithinDerivedBounds) {
  std::map<std::pair<int, bool>, double> err_at;  // (format, random) -> error at the previous N
  for (long n : {100L, 10000L, 1000000L})
    for (bool random : {false, true})
      for (AccumFormat f : kFormats) {
        const Case c{f, n, random};
        std::unique_ptr<AccumBuffer> dev;
        if (n <= 10000 && !random) {  // device runs: one upload, N launches
          AccumConfig cfg;
          cfg.width = cfg.height = side_for(n);
          cfg.channels = 1;
          cfg.accum = f;
          dev = std::make_unique<AccumBuffer>(shared_device(), cfg);
        }
        const Outcome o = run_case(c, dev.get());
        double max_err = 0, max_bound = 0;
        for (std::size_t i = 0; i < o.got.size(); ++i) {
          ASSERT_FALSE(std::isnan(o.got[i]));
          const double err = std::fabs(static_cast<double>(static_cast<long double>(o.got[i]) - o.exact[i]));
          const double b = bound(f, n, o.exact[i]);
          max_err = std::max(max_err, err);
          max_bound = std::max(max_bound, b);
          ASSERT_LE(err, b) << to_string(f) << " N=" << n << (random ? " random" : " constant") << " element " << i;
          if (f == AccumFormat::Snorm16) {  // truncation only lowers a sum of non-negative terms
            ASSERT_LE(o.got[i], static_cast<double>(o.exact[i]) + 1e-12);
            if (!random) {
              // A constant colour adds the same trunc(fl(0.7 * fl(w * 32767)))
              // LSBs on every pass (no wrap: N of them stay below 32767 * 0.7).
              const float w = 1.0f / static_cast<float>(n);
              const float q = 0.7f * (w * 32767.0f);
              const double lsb = std::trunc(static_cast<double>(q));
              ASSERT_EQ(o.got[i], static_cast<double>(n) * lsb / 32767.0) << "N=" << n << " element " << i;
            }
          }
        }
        table().push_back({to_string(f), n, random, max_err, max_bound});
        // Formats whose per-pass rounding is relative to the running sum.
        if (f == AccumFormat::Fp32c) {
          // "A few ulps whatever N": within one ulp of the exact value (ulp of 0.7 = 2^-24).
          EXPECT_LE(max_err, 0x1p-24) << "N=" << n;
        }
        if (f == AccumFormat::Fp64 && n <= 10000) {
          EXPECT_LT(max_err, 1e-12) << "N=" << n;
        }
        err_at[{static_cast<int>(f), random}] = max_err;
      }
  // Naive fp32 visibly grows: at N = 1e6 the constant colour is off by more
  // than 100 ulps of 0.7 (each ACCUM rounds at ulp(0.5..1) = 2^-24 while the
  // increment is 7e-7).
  const auto it = std::find_if(table().begin(), table().end(), [](const Row& r) {
    return r.format == "fp32" && r.n == 1000000 && !r.random;
  });
  ASSERT_NE(it, table().end());
  EXPECT_GT(it->max_error, 100 * 0x1p-24);

  const std::string dir = ACCUMCL_TEST_TMP;
  std::filesystem::create_directories(dir);
  std::ofstream csv(dir + "/precision.csv");
  csv << "format,n,colour,max_abs_error,bound\n";
  for (const Row& r : table())
    csv << r.format << "," << r.n << "," << (r.random ? "random" : "constant") << "," << r.max_error << ","
        << r.bound << "\n";
}

TEST(Precision, Fp16StagnatesWhereTheIncrementIsBelowHalfAnUlp) {
  // Beyond N*u16 = 1 the a-priori bound is empty; what holds is that the sum
  // stops growing once fl16(s + p) == s. The final value must be such a fixed
  // point and lie in [0, S + one ulp].
  for (long n : {10000L, 1000000L}) {
    const Outcome o = run_case({AccumFormat::Fp16, n, false}, nullptr);
    const float w = 1.0f / static_cast<float>(n);
    const float p = w * 0.7f;
    const float s = static_cast<float>(o.got[0]);
    EXPECT_EQ(float_to_half(s + p), float_to_half(s)) << "N=" << n << ": " << s << " still grows";
    EXPECT_GT(s, 0.0f);
    EXPECT_LT(s, 0.7f);
  }
}

TEST(Precision, Snorm16TenOver255Averaged4096TimesReturnsZero) {
  // c*w*32767 = (10/255)*(1/4096)*32767 = 0.3137... truncates to 0 on every pass.
  AccumConfig cfg;
  cfg.width = 2;
  cfg.height = 2;
  cfg.channels = 1;
  cfg.color = ColorFormat::Unorm8;
  cfg.accum = AccumFormat::Snorm16;
  AccumBuffer dev(shared_device(), cfg);
  dev.upload_color(Image(2, 2, 1, 10.0f / 255.0f));
  dev.clear(0.0f);
  for (int k = 0; k < 4096; ++k) dev.accum(1.0f / 4096.0f);
  dev.ret(1.0f);
  for (double a : dev.download_accum()) EXPECT_EQ(a, 0.0);
  for (float v : dev.download_color().pixels) EXPECT_EQ(v, 0.0f);
  // fp32 keeps it: 10/255 to within 8-bit rounding.
  cfg.accum = AccumFormat::Fp32;
  AccumBuffer f(shared_device(), cfg);
  f.upload_color(Image(2, 2, 1, 10.0f / 255.0f));
  f.clear(0.0f);
  for (int k = 0; k < 4096; ++k) f.accum(1.0f / 4096.0f);
  f.ret(1.0f);
  for (float v : f.download_color().pixels) EXPECT_EQ(unorm8_from_float(v), 10);
}

// ---- extremes: every format does what docs/precision.md says, none gives NaN ----

class Extremes : public ::testing::TestWithParam<AccumFormat> {
 protected:
  AccumConfig cfg() const {
    AccumConfig c;
    c.width = 2;
    c.height = 1;
    c.channels = 1;
    c.accum = GetParam();
    return c;
  }
  static void no_nan(const AccumBuffer& b) {
    for (double a : b.download_accum()) ASSERT_FALSE(std::isnan(a));
    for (float v : b.download_color().pixels) ASSERT_FALSE(std::isnan(v));
  }
};

TEST_P(Extremes, TinyWeights) {
  const AccumFormat f = GetParam();
  AccumBuffer b(shared_device(), cfg());
  Image im(2, 1, 1);
  im.pixels = {1.0f, 0.0f};
  b.upload_color(im);
  b.clear(0.0f);
  for (int k = 0; k < 10; ++k) b.accum(1e-8f);
  b.ret(1.0f);
  no_nan(b);
  const double exact = 10.0 * static_cast<double>(1e-8f);
  const double got = b.download_accum()[0];
  switch (f) {
    case AccumFormat::Fp32: EXPECT_NEAR(got, exact, 10 * kU32 * exact); break;
    case AccumFormat::Fp64:
    case AccumFormat::Fp32c: EXPECT_NEAR(got, exact, 1e-20); break;
    case AccumFormat::Fp16: EXPECT_EQ(got, 0.0); break;    // 1e-8 < 2^-25: rounds to 0 each time
    case AccumFormat::Snorm16: EXPECT_EQ(got, 0.0); break; // 1e-8 * 32767 < 1: truncates to 0
  }
  EXPECT_EQ(b.download_accum()[1], 0.0);  // colour 0
}

TEST_P(Extremes, ColoursZeroAndOneMultZeroAndMinusOne) {
  const AccumFormat f = GetParam();
  AccumBuffer b(shared_device(), cfg());
  Image im(2, 1, 1);
  im.pixels = {1.0f, 0.0f};
  b.upload_color(im);
  b.load(1.0f);
  EXPECT_EQ(b.download_accum()[0], 1.0);
  if (f == AccumFormat::Snorm16) {  // LOAD 1 of colour 1 stores 32767, which means 1.0
    const std::vector<std::uint8_t> raw = b.download_accum_raw();
    std::int16_t stored = 0;
    std::memcpy(&stored, raw.data(), sizeof stored);
    EXPECT_EQ(stored, 32767);
  }
  EXPECT_EQ(b.download_accum()[1], 0.0);
  b.ret(1.0f);
  EXPECT_EQ(unorm8_from_float(b.download_color().pixels[0]), 255);
  EXPECT_EQ(b.download_color().pixels[1], 0.0f);
  b.mult(-1.0f);
  EXPECT_EQ(b.download_accum()[0], -1.0);
  EXPECT_EQ(b.download_accum()[1], 0.0);
  b.ret(1.0f);  // negative values clamp to 0 in 8-bit colour; fp32 colour keeps them
  EXPECT_NEAR(b.download_color().pixels[0], -1.0f, 1e-6f);
  b.mult(0.0f);
  EXPECT_EQ(b.download_accum()[0], 0.0);
  no_nan(b);
}

TEST_P(Extremes, OverflowingAdd) {
  const AccumFormat f = GetParam();
  for (Overflow o : {Overflow::Wrap, Overflow::Saturate}) {
    AccumConfig c = cfg();
    c.overflow = o;
    AccumBuffer b(shared_device(), c);
    b.clear(1.0f);
    b.add(0.75f);
    const double got = b.download_accum()[0];
    if (f == AccumFormat::Snorm16) {
      // 32767 + trunc(0.75*32767) = 32767 + 24575 = 57342: wraps to -8194 or saturates.
      EXPECT_EQ(got, o == Overflow::Wrap ? -8194 / 32767.0 : 1.0);
    } else {
      EXPECT_EQ(got, 1.75);  // float formats hold 1.75 exactly
    }
    // Past each float format's range: infinity for fp16 and fp32(c), finite fp64.
    b.add(60000.0f);
    b.add(3e38f);
    b.add(3e38f);
    no_nan(b);
    const double big = b.download_accum()[0];
    if (f == AccumFormat::Fp64) {
      EXPECT_TRUE(std::isfinite(big));
    } else if (f != AccumFormat::Snorm16) {
      EXPECT_TRUE(std::isinf(big));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllFormats, Extremes,
                         ::testing::Values(AccumFormat::Fp32, AccumFormat::Fp64, AccumFormat::Fp32c,
                                           AccumFormat::Fp16, AccumFormat::Snorm16),
                         [](const auto& info) { return to_string(info.param); });

}  // namespace
}  // namespace accumcl
