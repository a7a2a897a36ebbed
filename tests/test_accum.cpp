// The accumulation-buffer kernels against the plain C++ reference, known
// values from the definitions (Mesa's FLOAT_TO_SHORT, IEEE binary16,
// float_to_ubyte), the scissor rectangle and the T-buffer's rules.
#include "accumcl/accum_buffer.hpp"
#include "accumcl/error.hpp"
#include "accumcl/tbuffer.hpp"
#include "device_fixture.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <tuple>

namespace accumcl {
namespace {

using testing::shared_device;

Image random_image(std::mt19937& rng, int w, int h, int c, float lo, float hi) {
  std::uniform_real_distribution<float> u(lo, hi);
  Image im(w, h, c);
  for (float& p : im.pixels) p = u(rng);
  return im;
}

// ULP distance between two floats or doubles of the same sign class.
template <class F>
std::int64_t ulp_distance(F a, F b) {
  using I = std::conditional_t<sizeof(F) == 4, std::int32_t, std::int64_t>;
  I ia = std::bit_cast<I>(a), ib = std::bit_cast<I>(b);
  if (ia < 0) ia = std::numeric_limits<I>::min() - ia;
  if (ib < 0) ib = std::numeric_limits<I>::min() - ib;
  const std::int64_t d = static_cast<std::int64_t>(ia) - static_cast<std::int64_t>(ib);
  return d < 0 ? -d : d;
}

// Compares raw accumulation storage: bit-exact for integer formats, fp16 and
// fp32c; within 1 ulp for fp32 and fp64.
::testing::AssertionResult same_accum(AccumFormat f, const std::vector<std::uint8_t>& dev,
                                      const std::vector<std::uint8_t>& ref) {
  if (dev.size() != ref.size()) return ::testing::AssertionFailure() << "sizes differ";
  if (f == AccumFormat::Fp32 || f == AccumFormat::Fp64) {
    const std::size_t sz = f == AccumFormat::Fp32 ? 4 : 8;
    for (std::size_t i = 0; i < dev.size() / sz; ++i) {
      std::int64_t d;
      if (sz == 4) {
        float a, b;
        std::memcpy(&a, &dev[4 * i], 4);
        std::memcpy(&b, &ref[4 * i], 4);
        d = (a == b) ? 0 : ulp_distance(a, b);
      } else {
        double a, b;
        std::memcpy(&a, &dev[8 * i], 8);
        std::memcpy(&b, &ref[8 * i], 8);
        d = (a == b) ? 0 : ulp_distance(a, b);
      }
      if (d > 1) return ::testing::AssertionFailure() << "element " << i << " differs by " << d << " ulp";
    }
    return ::testing::AssertionSuccess();
  }
  for (std::size_t i = 0; i < dev.size(); ++i)
    if (dev[i] != ref[i])
      return ::testing::AssertionFailure() << "byte " << i << ": device " << int(dev[i])
                                           << ", reference " << int(ref[i]);
  return ::testing::AssertionSuccess();
}

::testing::AssertionResult same_color(ColorFormat f, const Image& dev, const Image& ref) {
  for (std::size_t i = 0; i < dev.pixels.size(); ++i) {
    const float a = dev.pixels[i], b = ref.pixels[i];
    const bool ok = f == ColorFormat::Unorm8 ? a == b : (a == b || ulp_distance(a, b) <= 1);
    if (!ok) return ::testing::AssertionFailure() << "colour " << i << ": device " << a << ", reference " << b;
  }
  return ::testing::AssertionSuccess();
}

using Combo = std::tuple<AccumFormat, ColorFormat, Overflow, int>;

class AccumVsReference : public ::testing::TestWithParam<Combo> {};

TEST_P(AccumVsReference, RandomOpSequencesMatchBitForBit) {
  const auto [accum, color, overflow, channels] = GetParam();
  AccumConfig cfg;
  cfg.width = 13;
  cfg.height = 7;
  cfg.channels = channels;
  cfg.accum = accum;
  cfg.color = color;
  cfg.overflow = overflow;
  AccumBuffer dev(shared_device(), cfg);
  ReferenceAccumBuffer ref(cfg);
  std::mt19937 rng(1234 + static_cast<int>(accum) * 31 + static_cast<int>(color) * 7 + channels);
  std::uniform_real_distribution<float> weight(-2.0f, 2.0f);
  std::uniform_int_distribution<int> pick(0, 6);
  // fp32 colours go outside [0, 1] (negative included); unorm8 quantises them.
  const float clo = color == ColorFormat::Fp32 ? -0.5f : 0.0f;
  const float chi = color == ColorFormat::Fp32 ? 1.5f : 1.0f;
  for (int step = 0; step < 60; ++step) {
    const int op = step == 0 ? 0 : pick(rng);
    const float v = weight(rng);
    std::string what;
    switch (op) {
      case 0: dev.clear(v); ref.clear(v); what = "clear"; break;
      case 1: case 2: {
        const Image im = random_image(rng, cfg.width, cfg.height, channels, clo, chi);
        dev.upload_color(im);
        ref.upload_color(im);
        if (op == 1) { dev.accum(v); ref.accum(v); what = "accum"; }
        else { dev.load(v); ref.load(v); what = "load"; }
        break;
      }
      case 3: dev.add(v * 0.5f); ref.add(v * 0.5f); what = "add"; break;
      case 4: dev.mult(v); ref.mult(v); what = "mult"; break;
      case 5: case 6: dev.ret(v); ref.ret(v); what = "return"; break;
    }
    ASSERT_TRUE(same_accum(accum, dev.download_accum_raw(), ref.download_accum_raw()))
        << "after step " << step << " (" << what << " " << v << ")";
    ASSERT_TRUE(same_color(color, dev.download_color(), ref.download_color()))
        << "after step " << step << " (" << what << " " << v << ")";
  }
}

std::string combo_name(const ::testing::TestParamInfo<Combo>& info) {
  const auto [a, c, o, ch] = info.param;
  return to_string(a) + "_" + to_string(c) + "_" + to_string(o) + "_c" + std::to_string(ch);
}

INSTANTIATE_TEST_SUITE_P(
    AllFormats, AccumVsReference,
    ::testing::Values(Combo{AccumFormat::Fp32, ColorFormat::Fp32, Overflow::Wrap, 4},
                      Combo{AccumFormat::Fp32, ColorFormat::Unorm8, Overflow::Wrap, 3},
                      Combo{AccumFormat::Fp64, ColorFormat::Fp32, Overflow::Wrap, 1},
                      Combo{AccumFormat::Fp64, ColorFormat::Unorm8, Overflow::Wrap, 4},
                      Combo{AccumFormat::Fp32c, ColorFormat::Fp32, Overflow::Wrap, 2},
                      Combo{AccumFormat::Fp32c, ColorFormat::Unorm8, Overflow::Wrap, 4},
                      Combo{AccumFormat::Fp16, ColorFormat::Fp32, Overflow::Wrap, 4},
                      Combo{AccumFormat::Fp16, ColorFormat::Unorm8, Overflow::Wrap, 1},
                      Combo{AccumFormat::Snorm16, ColorFormat::Fp32, Overflow::Wrap, 4},
                      Combo{AccumFormat::Snorm16, ColorFormat::Unorm8, Overflow::Wrap, 4},
                      Combo{AccumFormat::Snorm16, ColorFormat::Fp32, Overflow::Saturate, 3},
                      Combo{AccumFormat::Snorm16, ColorFormat::Unorm8, Overflow::Saturate, 1}),
    combo_name);

// ---- known values from the definitions ------------------------------------------

std::int16_t snorm16_at(const AccumBuffer& b, std::size_t i) {
  const auto raw = b.download_accum_raw();
  std::int16_t s;
  std::memcpy(&s, &raw[2 * i], 2);
  return s;
}

AccumConfig one_pixel(AccumFormat f, ColorFormat c = ColorFormat::Fp32, Overflow o = Overflow::Wrap) {
  AccumConfig cfg;
  cfg.width = 1;
  cfg.height = 1;
  cfg.channels = 1;
  cfg.accum = f;
  cfg.color = c;
  cfg.overflow = o;
  return cfg;
}

TEST(Snorm16, ClearIsMesasFloatToShort) {
  AccumBuffer b(shared_device(), one_pixel(AccumFormat::Snorm16));
  // FLOAT_TO_SHORT(v) = ((int)(65535 v) - 1) / 2, C division toward zero.
  const std::pair<float, int> cases[] = {{0.3f, 9829}, {-0.25f, -8192}, {1.0f, 32767},
                                         {-1.0f, -32768}, {0.0f, 0}, {2.0f, 32767} /* clamped */};
  for (auto [v, want] : cases) {
    b.clear(v);
    EXPECT_EQ(snorm16_at(b, 0), want) << "CLEAR " << v;
  }
}

TEST(Snorm16, AccumTruncatesAndWrapsOrSaturates) {
  Image one(1, 1, 1, 1.0f);
  {
    AccumBuffer b(shared_device(), one_pixel(AccumFormat::Snorm16));
    b.upload_color(one);
    b.load(0.5f);  // trunc(1 * 16383.5) = 16383
    EXPECT_EQ(snorm16_at(b, 0), 16383);
    b.accum(-0.25f);  // trunc(-8191.75) = -8191
    EXPECT_EQ(snorm16_at(b, 0), 16383 - 8191);
    b.load(1.0f);
    b.add(0.5f);  // 32767 + 16383 = 49150, wraps to 49150 - 65536
    EXPECT_EQ(snorm16_at(b, 0), 49150 - 65536);
    b.load(1.0f);
    b.mult(-1.0f);
    EXPECT_EQ(snorm16_at(b, 0), -32767);
    b.load(1.0f);
    b.mult(1.5f);  // trunc(49150.5) = 49150 wraps
    EXPECT_EQ(snorm16_at(b, 0), 49150 - 65536);
    b.load(3.0f);  // trunc(98301) = 98301 = 0x17FFD, low 16 bits 0x7FFD
    EXPECT_EQ(snorm16_at(b, 0), 0x7FFD);
    b.load(1e6f);  // 3.2767e10 leaves the int32 range: cvttss2si gives INT_MIN, low bits 0
    EXPECT_EQ(snorm16_at(b, 0), 0);
  }
  {
    AccumBuffer b(shared_device(), one_pixel(AccumFormat::Snorm16, ColorFormat::Fp32, Overflow::Saturate));
    b.upload_color(one);
    b.load(1.0f);
    b.add(0.5f);
    EXPECT_EQ(snorm16_at(b, 0), 32767);
    b.load(-1.0f);
    b.accum(-1.0f);
    EXPECT_EQ(snorm16_at(b, 0), -32768);
    b.load(3.0f);
    EXPECT_EQ(snorm16_at(b, 0), 32767);
  }
}

TEST(Snorm16, ReturnPacksToUnorm8WithClamp) {
  AccumConfig cfg = one_pixel(AccumFormat::Snorm16, ColorFormat::Unorm8);
  cfg.width = 3;
  AccumBuffer b(shared_device(), cfg);
  Image im(3, 1, 1);
  im.pixels = {0.0f, 128.0f / 255.0f, 1.0f};
  b.upload_color(im);
  b.load(1.0f);
  b.ret(2.0f);  // 0 -> 0; 128/255*2 > 1 -> 255; 1*2 -> 255
  Image out = b.download_color();
  EXPECT_EQ(unorm8_from_float(out.pixels[0]), 0);
  EXPECT_EQ(unorm8_from_float(out.pixels[1]), 255);
  EXPECT_EQ(unorm8_from_float(out.pixels[2]), 255);
  b.ret(-1.0f);  // negative -> 0
  out = b.download_color();
  EXPECT_EQ(unorm8_from_float(out.pixels[1]), 0);
  b.ret(0.5f);  // trunc(128/255*32767) = 16447; 16447*0.5/32767*255 = 63.99 -> 64
  out = b.download_color();
  EXPECT_EQ(unorm8_from_float(out.pixels[1]), 64);
}

TEST(Conversions, HalfRoundsToNearestEven) {
  EXPECT_EQ(float_to_half(1.0f), 0x3C00);
  EXPECT_EQ(float_to_half(-2.0f), 0xC000);
  EXPECT_EQ(float_to_half(65504.0f), 0x7BFF);
  EXPECT_EQ(float_to_half(65519.0f), 0x7BFF);
  EXPECT_EQ(float_to_half(65520.0f), 0x7C00);  // halfway to 2^16 rounds to even: infinity
  EXPECT_EQ(float_to_half(std::ldexp(1.0f, -24)), 0x0001);
  EXPECT_EQ(float_to_half(std::ldexp(1.0f, -25)), 0x0000);       // tie to even 0
  EXPECT_EQ(float_to_half(std::ldexp(3.0f, -25)), 0x0002);       // 1.5 units: tie to even 2
  EXPECT_EQ(float_to_half(std::ldexp(1.0f, -14)), 0x0400);       // smallest normal
  EXPECT_EQ(float_to_half(1.0f + std::ldexp(1.0f, -11)), 0x3C00);  // tie to even
  EXPECT_EQ(float_to_half(1.0f + std::ldexp(3.0f, -11)), 0x3C02);  // tie to even (up)
  EXPECT_EQ(float_to_half(1.0f / 3.0f), 0x3555);
  EXPECT_EQ(float_to_half(0.1f), 0x2E66);
  EXPECT_EQ(float_to_half(INFINITY), 0x7C00);
  EXPECT_TRUE(std::isnan(half_to_float(float_to_half(NAN))));
  for (std::uint32_t h = 0; h < 0x7C00; ++h)  // every finite half survives the round trip
    ASSERT_EQ(float_to_half(half_to_float(static_cast<std::uint16_t>(h))), h);
}

TEST(Conversions, HalfMatchesVstoreHalfRteOnEveryExponent) {
  // The host conversion against the device's vstore_half_rte, over floats of
  // every exponent from far below the subnormal halves to overflow.
  AccumConfig cfg = one_pixel(AccumFormat::Fp16);
  cfg.width = 4096;
  AccumBuffer b(shared_device(), cfg);
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::uint32_t> bits(0x30000000u, 0x47ffffffu);
  Image im(4096, 1, 1);
  for (float& p : im.pixels) p = std::bit_cast<float>(static_cast<std::uint32_t>(bits(rng) | (rng() & 0x80000000u)));
  b.upload_color(im);
  b.load(1.0f);
  const auto raw = b.download_accum_raw();
  for (int i = 0; i < 4096; ++i) {
    std::uint16_t h;
    std::memcpy(&h, &raw[2 * i], 2);
    ASSERT_EQ(h, float_to_half(im.pixels[i])) << "for " << im.pixels[i];
  }
  // ... and the OpenCL built-ins agree with both: vstore_half_rte on the same
  // floats, vload_half on every binary16 value.
  const char* src = R"CLC(
    __kernel void to_half(__global const float* in, __global half* out) {
      vstore_half_rte(in[get_global_id(0)], get_global_id(0), out);
    }
    __kernel void from_half(__global const half* in, __global float* out) {
      out[get_global_id(0)] = vload_half(get_global_id(0), in);
    })CLC";
  const Device& d = shared_device();
  cl::Program prog = d.build_source(src);
  cl::Buffer in(d.context(), static_cast<cl_mem_flags>(CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR), std::size_t{4096 * 4},
                im.pixels.data());
  cl::Buffer out(d.context(), CL_MEM_READ_WRITE, 4096 * 2);
  cl::Kernel k(prog, "to_half");
  k.setArg(0, in);
  k.setArg(1, out);
  d.queue().enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(4096));
  std::vector<std::uint16_t> hv(4096);
  d.queue().enqueueReadBuffer(out, CL_TRUE, 0, 4096 * 2, hv.data());
  for (int i = 0; i < 4096; ++i) ASSERT_EQ(hv[i], float_to_half(im.pixels[i])) << "for " << im.pixels[i];
  std::vector<std::uint16_t> all(65536);
  for (int h = 0; h < 65536; ++h) all[h] = static_cast<std::uint16_t>(h);
  cl::Buffer hin(d.context(), static_cast<cl_mem_flags>(CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR), std::size_t{65536 * 2},
                 all.data());
  cl::Buffer fout(d.context(), CL_MEM_WRITE_ONLY, 65536 * 4);
  cl::Kernel k2(prog, "from_half");
  k2.setArg(0, hin);
  k2.setArg(1, fout);
  d.queue().enqueueNDRangeKernel(k2, cl::NullRange, cl::NDRange(65536));
  std::vector<float> fv(65536);
  d.queue().enqueueReadBuffer(fout, CL_TRUE, 0, 65536 * 4, fv.data());
  for (int h = 0; h < 65536; ++h) {
    const float want = half_to_float(static_cast<std::uint16_t>(h));
    if (std::isnan(want)) ASSERT_TRUE(std::isnan(fv[h])) << h;
    else ASSERT_EQ(std::bit_cast<std::uint32_t>(fv[h]), std::bit_cast<std::uint32_t>(want)) << h;
  }
}

TEST(Conversions, DeviceHalfConversionsCoverEveryHalf) {
  // Every binary16 value through the device's acc_half_to_float (RETURN 1 to
  // fp32 colour) and back through acc_float_to_half (LOAD 1 of that colour).
  AccumConfig cfg = one_pixel(AccumFormat::Fp16);
  cfg.width = 256;
  cfg.height = 256;
  AccumBuffer b(shared_device(), cfg);
  Image im(256, 256, 1);
  for (int h = 0; h < 65536; ++h) {
    const float f = half_to_float(static_cast<std::uint16_t>(h));
    im.pixels[h] = std::isnan(f) ? 0.0f : f;
  }
  b.upload_color(im);
  b.load(1.0f);
  const auto raw = b.download_accum_raw();
  b.ret(1.0f);
  const Image back = b.download_color();
  for (int h = 0; h < 65536; ++h) {
    std::uint16_t got;
    std::memcpy(&got, &raw[2 * h], 2);
    ASSERT_EQ(got, float_to_half(im.pixels[h])) << h;
    ASSERT_EQ(std::bit_cast<std::uint32_t>(back.pixels[h]), std::bit_cast<std::uint32_t>(im.pixels[h])) << h;
  }
}

TEST(Conversions, Unorm8IsMesasFloatToUbyte) {
  EXPECT_EQ(unorm8_from_float(0.0f), 0);
  EXPECT_EQ(unorm8_from_float(-1.0f), 0);
  EXPECT_EQ(unorm8_from_float(NAN), 0);
  EXPECT_EQ(unorm8_from_float(1.0f), 255);
  EXPECT_EQ(unorm8_from_float(7.0f), 255);
  EXPECT_EQ(unorm8_from_float(0.5f), 128);  // 127.5: tie, to even
  for (int k = 0; k < 256; ++k) {
    EXPECT_EQ(unorm8_from_float(k / 255.0f), k);
    EXPECT_EQ(unorm8_from_float(unorm8_to_float(static_cast<std::uint8_t>(k))), k);
    // round to nearest: within half a step of k
    if (k < 255) {
      EXPECT_EQ(unorm8_from_float((k + 0.49f) / 255.0f), k);
    }
    if (k > 0) {
      EXPECT_EQ(unorm8_from_float((k - 0.49f) / 255.0f), k);
    }
  }
}

TEST(Fp32c, CompensationKeepsWhatFp32Loses) {
  // 1 + 1e-8 a thousand times: fp32 never moves off 1 (1e-8 < half an ulp
  // of 1), fp32c carries the 1e-5 in its low word.
  for (AccumFormat f : {AccumFormat::Fp32, AccumFormat::Fp32c}) {
    AccumBuffer b(shared_device(), one_pixel(f));
    b.upload_color(Image(1, 1, 1, 1.0f));
    b.load(1.0f);
    for (int i = 0; i < 1000; ++i) b.accum(1e-8f);
    const double got = b.download_accum()[0];
    const double exact = 1.0 + 1000.0 * static_cast<double>(1e-8f);
    if (f == AccumFormat::Fp32) EXPECT_EQ(got, 1.0);
    else EXPECT_NEAR(got, exact, 1e-12);
  }
}

// ---- scissor -----------------------------------------------------------------------

TEST(Scissor, OpsTouchOnlyTheRectangle) {
  for (AccumFormat f : {AccumFormat::Fp32, AccumFormat::Snorm16, AccumFormat::Fp32c}) {
    AccumConfig cfg;
    cfg.width = 11;
    cfg.height = 9;
    cfg.channels = 3;
    cfg.accum = f;
    AccumBuffer dev(shared_device(), cfg);
    ReferenceAccumBuffer ref(cfg);
    std::mt19937 rng(99);
    const Image im = random_image(rng, 11, 9, 3, 0.0f, 1.0f);
    dev.upload_color(im);
    ref.upload_color(im);
    dev.load(0.5f);
    ref.load(0.5f);
    const std::vector<double> before = dev.download_accum();
    const Rect r{3, 2, 5, 4};
    dev.set_scissor(r);
    ref.set_scissor(r);
    dev.accum(0.25f);
    ref.accum(0.25f);
    dev.mult(0.5f);
    ref.mult(0.5f);
    dev.ret(1.0f);
    ref.ret(1.0f);
    const std::vector<double> after = dev.download_accum();
    const Image col = dev.download_color();
    for (int y = 0; y < 9; ++y)
      for (int x = 0; x < 11; ++x)
        for (int c = 0; c < 3; ++c) {
          const std::size_t i = (static_cast<std::size_t>(y) * 11 + x) * 3 + c;
          const bool inside = x >= 3 && x < 8 && y >= 2 && y < 6;
          if (inside) {
            EXPECT_NE(after[i], before[i]) << x << "," << y;
          } else {
            EXPECT_EQ(after[i], before[i]) << x << "," << y;
            EXPECT_EQ(col.at(x, y, c), im.at(x, y, c)) << "colour outside the box changed";
          }
        }
    EXPECT_TRUE(same_accum(f, dev.download_accum_raw(), ref.download_accum_raw()));
    // A box partly outside the buffer is clipped; an empty one does nothing.
    dev.set_scissor(Rect{8, 7, 10, 10});
    ref.set_scissor(Rect{8, 7, 10, 10});
    dev.add(0.125f);
    ref.add(0.125f);
    dev.set_scissor(Rect{2, 2, 0, 3});
    dev.clear(1.0f);
    EXPECT_TRUE(same_accum(f, dev.download_accum_raw(), ref.download_accum_raw()));
  }
}

// ---- T-buffer ---------------------------------------------------------------------

TEST(TBufferRules, RefusesUnequalOrWrongCountSchedules) {
  EXPECT_NO_THROW(check_tbuffer_schedule({0.25, 0.25, 0.25, 0.25}, 4));
  for (const std::vector<double>& bad :
       {std::vector<double>{0.1, 0.2, 0.3, 0.4}, std::vector<double>{0.5, 0.5, 0.5, -0.5},
        std::vector<double>{0.0, 0.0, 0.0, 0.0}}) {
    try {
      check_tbuffer_schedule(bad, 4);
      FAIL() << "accepted unequal weights";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("--weighting importance"), std::string::npos) << e.what();
    }
  }
  try {
    check_tbuffer_schedule({0.5, 0.5}, 4);
    FAIL() << "accepted 2 passes for tbuffer:4";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("--weighting importance"), std::string::npos) << e.what();
  }
  EXPECT_EQ(parse_tbuffer_samples("8"), 8);
  EXPECT_THROW(parse_tbuffer_samples("3"), InputError);
  EXPECT_THROW(TBuffer(shared_device(), one_pixel(AccumFormat::Fp32), 16), InputError);
}

TEST(TBufferScanout, AveragesWithHalvesRoundedUp) {
  // Scan-out from the definition: nearest integer to sum/M, halves up.
  EXPECT_EQ(reference_tbuffer_scanout({0, 1, 1, 1}, 4, 1)[0], 1);   // 0.75 -> 1
  EXPECT_EQ(reference_tbuffer_scanout({0, 0, 0, 1}, 4, 1)[0], 0);   // 0.25 -> 0
  EXPECT_EQ(reference_tbuffer_scanout({0, 0, 1, 1}, 4, 1)[0], 1);   // 0.5 -> 1
  EXPECT_EQ(reference_tbuffer_scanout({254, 255}, 2, 1)[0], 255);   // 254.5 -> 255
  EXPECT_EQ(reference_tbuffer_scanout({255, 255, 255, 255, 255, 255, 255, 255}, 8, 1)[0], 255);

  for (ColorFormat color : {ColorFormat::Fp32, ColorFormat::Unorm8})
    for (int m : {2, 4, 8}) {
      AccumConfig cfg;
      cfg.width = 17;
      cfg.height = 5;
      cfg.channels = 3;
      cfg.color = color;
      TBuffer t(shared_device(), cfg, m);
      std::mt19937 rng(5 + m);
      std::vector<std::uint8_t> expect_sub;
      for (int k = 0; k < m; ++k) {
        const Image im = random_image(rng, 17, 5, 3, -0.1f, 1.1f);
        t.upload_color(im);
        t.commit(k);
        for (float p : im.pixels) expect_sub.push_back(unorm8_from_float(p));
      }
      ASSERT_EQ(t.download_sub_buffers(), expect_sub);
      t.scanout();
      const auto want = reference_tbuffer_scanout(expect_sub, m, 17 * 5 * 3);
      const Image out = t.download_color();
      for (std::size_t i = 0; i < want.size(); ++i)
        ASSERT_EQ(unorm8_from_float(out.pixels[i]), want[i]) << "M=" << m << " element " << i;
    }
}

TEST(TBufferScanout, EqualsTheAccumulationBufferAverageWithinOneStep) {
  // M equal weights 1/M in fp64 then RETURN to unorm8 is the exact average
  // rounded once; the T-buffer rounds each pass first, so it may differ by one step.
  const int m = 4;
  AccumConfig cfg;
  cfg.width = 32;
  cfg.height = 4;
  cfg.channels = 1;
  cfg.color = ColorFormat::Unorm8;
  cfg.accum = AccumFormat::Fp64;
  TBuffer t(shared_device(), cfg, m);
  AccumBuffer a(shared_device(), cfg);
  std::mt19937 rng(3);
  a.clear(0.0f);
  for (int k = 0; k < m; ++k) {
    const Image im = random_image(rng, 32, 4, 1, 0.0f, 1.0f);
    t.upload_color(im);
    t.commit(k);
    a.upload_color(im);
    a.accum(1.0f / m);
  }
  t.scanout();
  a.ret(1.0f);
  const Image tb = t.download_color(), ab = a.download_color();
  for (std::size_t i = 0; i < tb.pixels.size(); ++i)
    EXPECT_LE(std::abs(int(unorm8_from_float(tb.pixels[i])) - int(unorm8_from_float(ab.pixels[i]))), 1);
}

TEST(AccumConfigErrors, BadSizesAndChannelsAreInputErrors) {
  AccumConfig cfg = one_pixel(AccumFormat::Fp32);
  cfg.channels = 5;
  EXPECT_THROW(AccumBuffer(shared_device(), cfg), InputError);
  cfg.channels = 1;
  cfg.width = 0;
  EXPECT_THROW(AccumBuffer(shared_device(), cfg), InputError);
  AccumBuffer b(shared_device(), one_pixel(AccumFormat::Fp32));
  EXPECT_THROW(b.upload_color(Image(2, 1, 1)), InputError);
  EXPECT_THROW(parse_accum_format("fp8"), InputError);
  EXPECT_EQ(parse_accum_format("fp32c"), AccumFormat::Fp32c);
  EXPECT_EQ(accum_build_options(one_pixel(AccumFormat::Snorm16, ColorFormat::Unorm8, Overflow::Saturate)),
            "-DACC_FMT_SNORM16 -DACC_COLOR_UNORM8 -DACC_OVERFLOW_SATURATE");
}

TEST(AccumOpsCl, CompilesStandaloneWithEveryFormat) {
  for (const char* f : {"-DACC_FMT_FP32", "-DACC_FMT_FP64", "-DACC_FMT_FP32C", "-DACC_FMT_FP16",
                        "-DACC_FMT_SNORM16 -DACC_COLOR_UNORM8", ""})
    EXPECT_NO_THROW(shared_device().build_source(kernel_source("accum_ops.cl"), f)) << f;
}

}  // namespace
}  // namespace accumcl

namespace accumcl {
namespace {

TEST(AccumVsReferenceLarge, WholeFrameWorkGroupsMatch) {
  // 64x32x4 = 8192 elements: the whole-row path with explicit work-groups.
  for (AccumFormat f : {AccumFormat::Snorm16, AccumFormat::Fp32c, AccumFormat::Fp16}) {
    AccumConfig cfg;
    cfg.width = 64;
    cfg.height = 32;
    cfg.channels = 4;
    cfg.accum = f;
    cfg.color = ColorFormat::Unorm8;
    AccumBuffer dev(shared_device(), cfg);
    ReferenceAccumBuffer ref(cfg);
    std::mt19937 rng(17);
    dev.clear(0.1f);
    ref.clear(0.1f);
    for (int k = 0; k < 5; ++k) {
      const Image im = random_image(rng, 64, 32, 4, 0.0f, 1.0f);
      dev.upload_color(im);
      ref.upload_color(im);
      dev.accum(0.3f - 0.1f * k);
      ref.accum(0.3f - 0.1f * k);
    }
    dev.mult(-0.7f);
    ref.mult(-0.7f);
    dev.ret(-1.5f);
    ref.ret(-1.5f);
    EXPECT_TRUE(same_accum(f, dev.download_accum_raw(), ref.download_accum_raw())) << to_string(f);
    EXPECT_TRUE(same_color(cfg.color, dev.download_color(), ref.download_color())) << to_string(f);
  }
}

TEST(AccumVsReferenceLarge, Unorm8IntoSnorm16WithHugeWeightsMatches) {
  // With unorm8 colour the kernels take a shortcut while |w*32767| < 2^31
  // (c*(w*32767) then cannot leave the int32 range) and the general path
  // beyond it; both must equal the reference model, in both overflow modes.
  const float weights[] = {0.5f, 3.0f, -0.25f, 65537.99f, 65538.0f, -65538.0f, 1e6f, -1e6f, 1e20f,
                           std::numeric_limits<float>::infinity(),
                           -std::numeric_limits<float>::infinity()};
  for (Overflow o : {Overflow::Wrap, Overflow::Saturate}) {
    AccumConfig cfg;
    cfg.width = 64;
    cfg.height = 32;
    cfg.channels = 4;
    cfg.accum = AccumFormat::Snorm16;
    cfg.color = ColorFormat::Unorm8;
    cfg.overflow = o;
    AccumBuffer dev(shared_device(), cfg);
    ReferenceAccumBuffer ref(cfg);
    std::mt19937 rng(23);
    for (float w : weights) {
      const Image im = random_image(rng, 64, 32, 4, 0.0f, 1.0f);
      dev.upload_color(im);
      ref.upload_color(im);
      dev.load(w);
      ref.load(w);
      EXPECT_TRUE(same_accum(cfg.accum, dev.download_accum_raw(), ref.download_accum_raw()))
          << "LOAD " << w << ", " << to_string(o);
      dev.accum(w);
      ref.accum(w);
      EXPECT_TRUE(same_accum(cfg.accum, dev.download_accum_raw(), ref.download_accum_raw()))
          << "ACCUM " << w << ", " << to_string(o);
    }
  }
}

}  // namespace
}  // namespace accumcl
