// accumcl resample: weights, sequence discovery, edge modes, streaming, and the
// command end to end. Every expected value is computed here from the
// definition in docs/resample.md: input j at j/in_rate, output k at k/out_rate,
// t = (j/in_rate - k/out_rate) * out_rate in output frames, taps |t| <= R with
// h(t) != 0, weights h(t_j) / sum h (or h * out/in with --normalize exact).
#include "scene_builder.hpp"
#include "accumcl/accum_buffer.hpp"
#include "accumcl/error.hpp"
#include "accumcl/filter.hpp"
#include "accumcl/frames.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/renderer.hpp"
#include "accumcl/resample.hpp"
#include "cli_runner.hpp"
#include "device_fixture.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <mutex>
#include <random>
#include <set>

namespace accumcl {
namespace {

namespace fs = std::filesystem;
using testing::run_cli;
using testing::temp_dir;

// --- the definition, written out independently --------------------------------

struct RefSetup {
  double in_rate = 0, out_rate = 0;  // integers here, so t below is exact
  std::int64_t first = 0, last = 0;
  std::set<std::int64_t> missing;
  EdgeMode edges = EdgeMode::Renormalize;
  bool exact = false;
  double offset = 0;  // --shutter-offset, output frames
};

// The weights of output k, by brute force over a wide window of frames.
std::map<std::int64_t, double> reference_weights(const Filter& f, const RefSetup& s, std::int64_t k) {
  std::map<std::int64_t, double> h_of;
  double full = 0;
  const auto centre = static_cast<std::int64_t>(std::llround((k + s.offset) * s.in_rate / s.out_rate));
  const auto span = static_cast<std::int64_t>(std::ceil(f.radius() * s.in_rate / s.out_rate)) + 3;
  for (std::int64_t j = centre - span; j <= centre + span; ++j) {
    const double t = (j * s.out_rate - (k + s.offset) * s.in_rate) / s.in_rate;  // (j/in - (k+off)/out) * out
    if (std::abs(t) > f.radius()) continue;
    const double h = f.evaluate(t);
    if (h == 0) continue;
    full += h;
    std::int64_t use = j;
    if (j < s.first || j > s.last) {
      if (s.edges == EdgeMode::Renormalize) continue;
      use = std::clamp(j, s.first, s.last);  // Clamp (Strict never gets here)
    }
    if (s.missing.count(use)) continue;
    h_of[use] += h;
  }
  double kept = 0;
  for (const auto& [j, h] : h_of) kept += h;
  const double target = s.exact ? full * s.out_rate / s.in_rate : 1.0;
  for (auto& [j, h] : h_of) h *= target / kept;
  return h_of;
}

InputSequence sequence_of(const RefSetup& s) {
  InputSequence q;
  q.range = {s.first, s.last};
  q.missing.assign(s.missing.begin(), s.missing.end());
  return q;
}

ResampleParams params_of(const RefSetup& s) {
  ResampleParams p;
  p.in_rate = {s.in_rate, 1};
  p.out_rate = {s.out_rate, 1};
  p.edges = s.edges;
  p.normalize = s.exact ? Normalize::Exact : Normalize::Sum;
  p.allow_missing = !s.missing.empty();
  p.shutter_offset = s.offset;
  return p;
}

// Random frames, deterministic per (frame, seed).
Image random_frame(int w, int h, int c, std::int64_t frame, bool eight_bit, unsigned seed = 1) {
  std::mt19937 rng(seed * 100003u + static_cast<unsigned>(frame));
  Image img(w, h, c);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::uniform_int_distribution<int> q(0, 255);
  for (float& v : img.pixels) v = eight_bit ? static_cast<float>(q(rng)) / 255.0f : u(rng);
  return img;
}

// The weighted sum in double.
std::vector<double> weighted_sum(const std::map<std::int64_t, double>& w,
                                 const std::map<std::int64_t, Image>& frames) {
  std::vector<double> acc;
  for (const auto& [j, wj] : w) {
    const Image& img = frames.at(j);
    if (acc.empty()) acc.assign(img.pixels.size(), 0.0);
    for (std::size_t i = 0; i < acc.size(); ++i) acc[i] += wj * img.pixels[i];
  }
  return acc;
}

// --- parsing ---------------------------------------------------------------------

TEST(ResampleParse, Rates) {
  EXPECT_EQ(parse_rate("240").value(), 240.0);
  const Rate ntsc = parse_rate("24000/1001");
  EXPECT_EQ(ntsc.num, 24000);
  EXPECT_EQ(ntsc.den, 1001);
  const Rate dec = parse_rate("23.976");
  EXPECT_EQ(dec.num, 23976);
  EXPECT_EQ(dec.den, 1000);
  for (const char* bad : {"0", "-24", "abc", "24fps", "1/0", "", "inf", "nan"})
    EXPECT_THROW(parse_rate(bad), InputError) << bad;
}

TEST(ResampleParse, RangesAndModes) {
  const FrameRange r = parse_frame_range("3-17");
  EXPECT_EQ(r.first, 3);
  EXPECT_EQ(r.last, 17);
  const FrameRange neg = parse_frame_range("-5--1");
  EXPECT_EQ(neg.first, -5);
  EXPECT_EQ(neg.last, -1);
  EXPECT_EQ(parse_frame_range("7").size(), 1);
  EXPECT_THROW(parse_frame_range("9-3"), InputError);
  EXPECT_THROW(parse_frame_range("a-b"), InputError);
  EXPECT_EQ(parse_edge_mode("clamp"), EdgeMode::Clamp);
  EXPECT_THROW(parse_edge_mode("wrap"), InputError);
}

TEST(ResampleParse, FilterTimeIsExactForIntegerRates) {
  ResampleParams p;
  p.in_rate = {240, 1};
  p.out_rate = {24, 1};
  EXPECT_EQ(filter_time(p, 10, 0), 1.0);    // 10/240 s after frame 0 = one 24 fps frame
  EXPECT_EQ(filter_time(p, 5, 0), 0.5);
  EXPECT_EQ(filter_time(p, 235, 24), -0.5);
  p.in_rate = {60, 1};
  EXPECT_EQ(filter_time(p, 3, 1), 0.2);     // (3/60 - 1/24) * 24 = 0.2
}

// --- sequence discovery -------------------------------------------------------------

TEST(ResampleSequence, DiscoversRangeAndHoles) {
  const std::string dir = temp_dir("resample_discover");
  const Image img(2, 2, 1, 0.5f);
  for (int f : {3, 4, 6, 7}) write_image(frame_path(dir + "/f.####.exr", f), img);
  write_image(dir + "/f.03.exr", img);   // wrong padding: not part of the sequence
  write_image(dir + "/g.0005.exr", img); // another sequence
  const InputSequence s = discover_sequence(dir + "/f.####.exr");
  EXPECT_EQ(s.range.first, 3);
  EXPECT_EQ(s.range.last, 7);
  EXPECT_EQ(s.missing, std::vector<std::int64_t>{5});
  EXPECT_FALSE(s.exists(5));
  EXPECT_TRUE(s.exists(6));
  const InputSequence p = discover_sequence(dir + "/f.%04d.exr");
  EXPECT_EQ(p.range.first, 3);
  const InputSequence r = discover_sequence(dir + "/f.####.exr", FrameRange{4, 9});
  EXPECT_EQ(r.missing, (std::vector<std::int64_t>{5, 8, 9}));
  EXPECT_THROW(discover_sequence(dir + "/none.####.exr"), InputError);
  EXPECT_THROW(discover_sequence(dir + "/f.exr"), InputError);
}

// 8-bit inputs are read as stored, k -> k * (1/255.f), alpha or not (OIIO
// would otherwise premultiply a PNG's colour by its alpha), and written back
// bit for bit: the 8-bit exactness below depends on it.
TEST(ResampleSequence, EightBitValuesReadAsStored) {
  const std::string dir = temp_dir("resample_u8_io");
  Image img(256, 1, 4);
  for (int k = 0; k < 256; ++k) {
    img.at(k, 0, 0) = k / 255.0f;
    img.at(k, 0, 1) = (255 - k) / 255.0f;
    img.at(k, 0, 2) = (k * 7 % 256) / 255.0f;
    img.at(k, 0, 3) = (k % 3 == 0 ? 0 : 128) / 255.0f;
  }
  write_image(dir + "/a.png", img);
  const Image back = read_image(dir + "/a.png");
  for (int k = 0; k < 256; ++k) {
    EXPECT_EQ(back.at(k, 0, 0), static_cast<float>(k) * (1.0f / 255.0f)) << k;
    EXPECT_EQ(back.at(k, 0, 1), static_cast<float>(255 - k) * (1.0f / 255.0f)) << k;
    EXPECT_EQ(back.at(k, 0, 2), static_cast<float>(k * 7 % 256) * (1.0f / 255.0f)) << k;
    EXPECT_EQ(back.at(k, 0, 3), static_cast<float>(k % 3 == 0 ? 0 : 128) * (1.0f / 255.0f)) << k;
  }
}

// --- weights -----------------------------------------------------------------------

void expect_plan_matches(const Filter& f, const RefSetup& s, std::int64_t k) {
  const OutputPlan plan = plan_output(f, params_of(s), sequence_of(s), k);
  const auto ref = reference_weights(f, s, k);
  ASSERT_EQ(plan.taps.size(), ref.size()) << f.spec() << " output " << k;
  std::size_t i = 0;
  for (const auto& [j, w] : ref) {
    EXPECT_EQ(plan.taps[i].frame, j) << f.spec() << " output " << k;
    EXPECT_NEAR(plan.taps[i].weight, w, 1e-12) << f.spec() << " output " << k << " frame " << j;
    ++i;
  }
}

TEST(ResampleWeights, MatchTheDefinition) {
  for (const char* spec : {"triangle", "gaussian:sigma=0.5", "box:width=0.5", "catmull-rom",
                           "lanczos:a=2", "mitchell", "bspline"}) {
    const auto f = parse_filter(spec);
    for (auto [in, out] : {std::pair{480.0, 24.0}, {60.0, 24.0}, {120.0, 25.0}, {24.0, 24.0}}) {
      for (EdgeMode e : {EdgeMode::Renormalize, EdgeMode::Clamp}) {
        for (bool exact : {false, true}) {
          RefSetup s{in, out, 0, static_cast<std::int64_t>(4 * in / out), {}, e, exact};
          for (std::int64_t k = 0; k <= 4; ++k) expect_plan_matches(*f, s, k);
        }
      }
    }
  }
}

TEST(ResampleWeights, ShutterOffsetMovesTheCentre) {
  const auto tri = parse_filter("triangle:radius=0.5");
  RefSetup s{96, 24, 0, 40, {}, EdgeMode::Renormalize, false, 0.25};
  for (std::int64_t k = 1; k <= 8; ++k) expect_plan_matches(*tri, s, k);
  // Centred at input 4k + 1: taps 4k - 0 .. 4k + 2 (h = 0 at |t| = 0.5, input 4k-1 and 4k+3).
  const OutputPlan p = plan_output(*tri, params_of(s), sequence_of(s), 2);
  ASSERT_EQ(p.taps.size(), 3u);
  EXPECT_EQ(p.taps[0].frame, 8);
  EXPECT_EQ(p.taps[2].frame, 10);
  EXPECT_NEAR(p.taps[1].weight, 0.5, 1e-15);  // h(0) = 2, h(+-0.25) = 1: 2 / 4
}

TEST(ResampleWeights, SumToOneAndExactIsQuadrature) {
  const auto g = parse_filter("gaussian:sigma=0.5");
  RefSetup s{480, 24, 0, 2000, {}, EdgeMode::Renormalize, false};
  double sum = 0;
  for (const Tap& t : plan_output(*g, params_of(s), sequence_of(s), 20).taps) sum += t.weight;
  EXPECT_NEAR(sum, 1.0, 1e-12);
  // Exact: h(t_j) * 24/480 is a Riemann sum of the unit-area filter.
  s.exact = true;
  double q = 0;
  for (const Tap& t : plan_output(*g, params_of(s), sequence_of(s), 20).taps) {
    EXPECT_NEAR(t.weight, g->evaluate(filter_time(params_of(s), t.frame, 20)) / 20.0, 1e-15);
    q += t.weight;
  }
  EXPECT_NEAR(q, 1.0, 1e-3);
  EXPECT_NE(q, 1.0);
}

TEST(ResampleWeights, CombTakesTheNearestFrame) {
  const auto comb = parse_filter("comb");
  RefSetup s{60, 24, 0, 100, {}, EdgeMode::Renormalize, false};
  for (std::int64_t k = 0; k < 10; ++k) {
    const OutputPlan p = plan_output(*comb, params_of(s), sequence_of(s), k);
    ASSERT_EQ(p.taps.size(), 1u);
    // Output k at k/24 s; the nearest 60 fps frame is round(2.5 k), ties to the later.
    EXPECT_EQ(p.taps[0].frame, static_cast<std::int64_t>(std::floor(2.5 * k + 0.5)));
    EXPECT_EQ(p.taps[0].weight, 1.0);
  }
}

TEST(ResampleWeights, EdgesAndMissing) {
  const auto tri = parse_filter("triangle");
  RefSetup s{96, 24, 0, 40, {}, EdgeMode::Strict, false};
  // Output 0's support reaches frames -3..-1.
  EXPECT_FALSE(support_complete(*tri, params_of(s), sequence_of(s), 0));
  EXPECT_TRUE(support_complete(*tri, params_of(s), sequence_of(s), 1));
  EXPECT_THROW(plan_output(*tri, params_of(s), sequence_of(s), 0), InputError);
  std::int64_t dropped = -1;
  const FrameRange r = default_output_frames(*tri, params_of(s), sequence_of(s), &dropped);
  EXPECT_EQ(r.first, 1);
  EXPECT_EQ(r.last, 9);  // output 10 would need frames 41..43
  EXPECT_EQ(dropped, 2);
  s.edges = EdgeMode::Renormalize;
  const FrameRange all = default_output_frames(*tri, params_of(s), sequence_of(s));
  EXPECT_EQ(all.first, 0);
  EXPECT_EQ(all.last, 10);
  // A hole in the middle names the frame.
  InputSequence holed = sequence_of(s);
  holed.pattern = "render/f.####.exr";
  holed.missing = {17};
  try {
    plan_output(*tri, params_of(s), holed, 4);
    ADD_FAILURE() << "expected an error for the missing frame";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("render/f.0017.exr"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(plan_output(*tri, params_of(s), holed, 6));  // 6 uses 21..27 only
  s.missing = {17};
  expect_plan_matches(*tri, s, 4);  // --allow-missing: dropped and renormalised
  s.edges = EdgeMode::Clamp;
  expect_plan_matches(*tri, s, 4);
  expect_plan_matches(*tri, s, 0);
}

TEST(ResampleWeights, NonIntegerRatioOutputRange) {
  const auto g = parse_filter("gaussian:sigma=0.5");
  // 120 fps frames 0..119 span 0..119/120 s; 25 fps centres k/25 <= 0.99167 -> k <= 24.
  RefSetup s{120, 25, 0, 119, {}, EdgeMode::Renormalize, false};
  const FrameRange r = default_output_frames(*g, params_of(s), sequence_of(s));
  EXPECT_EQ(r.first, 0);
  EXPECT_EQ(r.last, 24);
  // Frames 1..120: frame 1 is at 1/120 s, so output 0 (t = 0) is left out.
  s.first = 1;
  s.last = 120;
  EXPECT_EQ(default_output_frames(*g, params_of(s), sequence_of(s)).first, 1);
  EXPECT_EQ(default_output_frames(*g, params_of(s), sequence_of(s)).last, 25);
}

// --- streaming on the device -----------------------------------------------------------

class ResampleDevice : public testing::DeviceTest {};

TEST_F(ResampleDevice, EachFrameDecodedOnceAndRingBounded) {
  const auto tri = parse_filter("triangle");
  RefSetup s{200, 10, 0, 400, {}, EdgeMode::Renormalize, false};
  const ResampleParams p = params_of(s);
  const InputSequence seq = sequence_of(s);
  const auto plans = plan_outputs(*tri, p, seq, default_output_frames(*tri, p, seq));
  std::mutex m;
  std::map<std::int64_t, int> loads;
  std::map<std::int64_t, Image> frames;
  for (std::int64_t j = 0; j <= 400; ++j) frames[j] = random_frame(5, 3, 3, j, false);
  ResampleRun run;
  run.decode_threads = 2;
  run.load = [&](std::int64_t j) {
    std::lock_guard<std::mutex> lock(m);
    ++loads[j];
    return frames.at(j);
  };
  std::vector<std::int64_t> stored;
  std::map<std::int64_t, Image> outs;
  run.store = [&](std::int64_t k, Image&& img) {
    stored.push_back(k);
    outs[k] = std::move(img);
  };
  const ResampleStats st = resample_sequence(device(), plans, run);
  EXPECT_EQ(st.outputs, 21);
  // A 200 -> 10 triangle of radius 1 has 39 taps per output (|j - 20k| <= 19;
  // h is 0 at the ends): frame 20m feeds output m only, every other frame two
  // outputs. Each of the 401 frames is read exactly once.
  EXPECT_EQ(loads.size(), 401u);
  for (const auto& [j, n] : loads) EXPECT_EQ(n, 1) << "frame " << j;
  EXPECT_EQ(st.inputs_decoded, static_cast<std::int64_t>(loads.size()));
  // 2 * decode_threads in the decoder and at most 7 in the mixer's batch of
  // 8 (these frames are small), far below the 39-frame support.
  EXPECT_LE(st.peak_ring_frames, 4u + kResampleBatchFrames - 1);
  EXPECT_GT(st.peak_ring_frames, 4u);  // the batch is used
  EXPECT_LT(st.launches, st.taps / 4);  // up to 8 taps per launch
  for (std::size_t i = 0; i < stored.size(); ++i) EXPECT_EQ(stored[i], static_cast<std::int64_t>(i));
  for (std::int64_t k : {0, 7, 20}) {
    const auto ref = weighted_sum(reference_weights(*tri, s, k), frames);
    const Image& o = outs.at(k);
    for (std::size_t i = 0; i < ref.size(); ++i) ASSERT_NEAR(o.pixels[i], ref[i], 1e-6) << k;
  }
}

// The chosen accumulation format does the mixing: the output equals the
// accumulation-buffer reference model (ReferenceAccumBuffer) running the same
// ops — CLEAR 0, per tap upload + ACCUM w (increasing frame), RETURN 1 —
// bit for bit for snorm16, within fp32 rounding for fp64 (and fp64 within
// 1e-7 of the double-precision sum).
TEST_F(ResampleDevice, AccumFormatsRunTheSameOps) {
  const auto g = parse_filter("gaussian:sigma=0.5");
  RefSetup s{60, 24, 0, 24, {}, EdgeMode::Renormalize, false};
  const ResampleParams p = params_of(s);
  const InputSequence seq = sequence_of(s);
  const auto plans = plan_outputs(*g, p, seq, default_output_frames(*g, p, seq));
  std::map<std::int64_t, Image> frames;
  for (std::int64_t j = 0; j <= 24; ++j) frames[j] = random_frame(6, 5, 3, j, true);
  for (AccumFormat f : {AccumFormat::Snorm16, AccumFormat::Fp64}) {
    SCOPED_TRACE(to_string(f));
    ResampleRun run;
    run.accum = f;
    run.load = [&](std::int64_t j) { return frames.at(j); };
    std::map<std::int64_t, Image> outs;
    run.store = [&](std::int64_t k, Image&& img) { outs[k] = std::move(img); };
    resample_sequence(device(), plans, run);
    ASSERT_EQ(outs.size(), plans.size());
    AccumConfig cfg;
    cfg.width = 6;
    cfg.height = 5;
    cfg.channels = 3;
    cfg.accum = f;
    for (const OutputPlan& plan : plans) {
      ReferenceAccumBuffer ref(cfg);
      ref.clear(0.0f);
      for (const Tap& t : plan.taps) {
        ref.upload_color(frames.at(t.frame));
        ref.accum(static_cast<float>(t.weight));
      }
      ref.ret(1.0f);
      const Image want = ref.download_color();
      const Image& got = outs.at(plan.frame);
      const auto exact = weighted_sum(reference_weights(*g, s, plan.frame), frames);
      for (std::size_t i = 0; i < want.pixels.size(); ++i) {
        if (f == AccumFormat::Snorm16) {
          ASSERT_EQ(got.pixels[i], want.pixels[i]) << plan.frame << " " << i;
          // 16 bits: each ACCUM truncates c*w*32767, so at most one unit per tap.
          ASSERT_NEAR(got.pixels[i], exact[i], plan.taps.size() / 32767.0 + 1e-6);
        } else {
          ASSERT_NEAR(got.pixels[i], want.pixels[i], 1e-7) << plan.frame << " " << i;
          ASSERT_NEAR(got.pixels[i], exact[i], 1e-7) << plan.frame << " " << i;
        }
      }
    }
  }
}

// resample accumulates from each decoded frame where it lies (accum_from on a
// buffer of floats, accum_from_unorm8 on an 8-bit file's bytes) instead of
// uploading it into every output's colour buffer: the accumulation storage
// must be what upload_color + accum gives, bit for bit, in every format,
// also under a scissor and for ACCUM 0 (skipped).
TEST_F(ResampleDevice, AccumFromEqualsUploadAndAccum) {
  const int w = 37, h = 11, c = 3;
  const std::size_t n = static_cast<std::size_t>(w) * h * c;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.5f, 2.5f);
  std::uniform_int_distribution<int> q(0, 255);
  std::vector<Image> floats, from_bytes;
  std::vector<std::vector<std::uint8_t>> bytes;
  for (int f = 0; f < 4; ++f) {
    Image a(w, h, c), b(w, h, c);
    std::vector<std::uint8_t> k(n);
    for (std::size_t i = 0; i < n; ++i) {
      a.pixels[i] = u(rng);
      k[i] = static_cast<std::uint8_t>(q(rng));
      b.pixels[i] = static_cast<float>(k[i]) * (1.0f / 255.0f);  // as read_image converts 8-bit
    }
    floats.push_back(a);
    from_bytes.push_back(b);
    bytes.push_back(k);
  }
  const float weights[] = {0.3f, -0.7f, 0.0f, 1.25f};
  std::vector<AccumFormat> formats = {AccumFormat::Fp32, AccumFormat::Fp32c, AccumFormat::Fp16,
                                      AccumFormat::Snorm16};
  if (device().info().fp64) formats.push_back(AccumFormat::Fp64);
  for (AccumFormat fmt : formats) {
    for (bool scissor : {false, true}) {
      SCOPED_TRACE(to_string(fmt) + (scissor ? " scissor" : ""));
      AccumConfig cfg;
      cfg.width = w;
      cfg.height = h;
      cfg.channels = c;
      cfg.accum = fmt;
      AccumBuffer up_f(device(), cfg), from_f(device(), cfg), up_u8(device(), cfg), from_u8(device(), cfg);
      for (AccumBuffer* b : {&up_f, &from_f, &up_u8, &from_u8}) {
        if (scissor) b->set_scissor(Rect{5, 2, 20, 7});
        b->clear(0.25f);
      }
      for (int f = 0; f < 4; ++f) {
        cl::Buffer df(device().context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, n * sizeof(float),
                      floats[f].pixels.data());
        cl::Buffer du8(device().context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, n, bytes[f].data());
        up_f.upload_color(floats[f]);
        up_f.accum(weights[f]);
        from_f.accum_from(df, weights[f]);
        up_u8.upload_color(from_bytes[f]);
        up_u8.accum(weights[f]);
        from_u8.accum_from_unorm8(du8, weights[f]);
        from_f.finish();
      }
      EXPECT_EQ(from_f.download_accum_raw(), up_f.download_accum_raw());
      EXPECT_EQ(from_u8.download_accum_raw(), up_u8.download_accum_raw());
      // Not vacuous: the frames changed the storage (here: from its CLEAR value).
      AccumBuffer cleared(device(), cfg);
      cleared.clear(0.25f);
      EXPECT_NE(from_f.download_accum_raw(), cleared.download_accum_raw());
      EXPECT_NE(from_u8.download_accum_raw(), cleared.download_accum_raw());
      // The colour buffer is not touched by accum_from: still zero.
      const Image col = from_f.download_color();
      EXPECT_TRUE(std::all_of(col.pixels.begin(), col.pixels.end(), [](float v) { return v == 0.0f; }));
    }
  }
}

// resample accumulates up to 8 taps of an output in one launch
// (accum_from_many): the storage must be bit for bit what one launch per tap
// gives (accum_from / accum_from_unorm8, in the same order), and what the
// plain C++ model gives for upload + ACCUM per tap (ReferenceAccumBuffer), in
// every format, for 1 to 8 taps, with an ACCUM 0 among them (skipped), under a
// scissor too, and over several calls in a row (8 + 3 taps).
TEST_F(ResampleDevice, AccumFromManyEqualsOneLaunchPerTap) {
  const int w = 29, h = 7, c = 3;
  const std::size_t n = static_cast<std::size_t>(w) * h * c;
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1.5f, 2.5f), uw(-0.9f, 0.9f);
  std::uniform_int_distribution<int> q(0, 255);
  const int kTaps = 11;
  std::vector<Image> floats, from_bytes;
  std::vector<std::vector<std::uint8_t>> bytes;
  std::vector<float> weights;
  for (int f = 0; f < kTaps; ++f) {
    Image a(w, h, c), b(w, h, c);
    std::vector<std::uint8_t> k(n);
    for (std::size_t i = 0; i < n; ++i) {
      a.pixels[i] = u(rng);
      k[i] = static_cast<std::uint8_t>(q(rng));
      b.pixels[i] = static_cast<float>(k[i]) * (1.0f / 255.0f);
    }
    floats.push_back(a);
    from_bytes.push_back(b);
    bytes.push_back(k);
    weights.push_back(f == 3 ? 0.0f : uw(rng));
  }
  std::vector<cl::Buffer> df, du8;
  for (int f = 0; f < kTaps; ++f) {
    df.emplace_back(device().context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, n * sizeof(float),
                    floats[f].pixels.data());
    du8.emplace_back(device().context(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, n, bytes[f].data());
  }
  std::vector<AccumFormat> formats = {AccumFormat::Fp32, AccumFormat::Fp32c, AccumFormat::Fp16,
                                      AccumFormat::Snorm16};
  if (device().info().fp64) formats.push_back(AccumFormat::Fp64);
  // (first tap, count) of each call: 1..8 taps alone, then 8 + 3 in a row.
  std::vector<std::vector<std::pair<int, int>>> calls;
  for (int m = 1; m <= 8; ++m) calls.push_back({{0, m}});
  calls.push_back({{0, 8}, {8, 3}});
  for (AccumFormat fmt : formats)
    for (bool scissor : {false, true})
      for (bool unorm8 : {false, true})
        for (const auto& call : calls) {
          const int taps = call.back().first + call.back().second;
          SCOPED_TRACE(to_string(fmt) + (scissor ? " scissor" : "") + (unorm8 ? " unorm8" : " float") + " taps " +
                       std::to_string(taps) + " calls " + std::to_string(call.size()));
          AccumConfig cfg;
          cfg.width = w;
          cfg.height = h;
          cfg.channels = c;
          cfg.accum = fmt;
          AccumBuffer many(device(), cfg), one(device(), cfg);
          ReferenceAccumBuffer ref(cfg);
          for (AccumBuffer* b : {&many, &one}) {
            if (scissor) b->set_scissor(Rect{4, 1, 17, 5});
            b->clear(0.125f);
          }
          if (scissor) ref.set_scissor(Rect{4, 1, 17, 5});
          ref.clear(0.125f);
          for (const auto& [first, count] : call) {
            std::vector<const cl::Buffer*> src;
            for (int f = first; f < first + count; ++f) src.push_back(unorm8 ? &du8[f] : &df[f]);
            many.accum_from_many(src.data(), weights.data() + first, static_cast<std::size_t>(count), unorm8);
          }
          for (int f = 0; f < taps; ++f) {
            if (unorm8) one.accum_from_unorm8(du8[f], weights[f]);
            else one.accum_from(df[f], weights[f]);
            ref.upload_color(unorm8 ? from_bytes[f] : floats[f]);
            ref.accum(weights[f]);
          }
          const auto got = many.download_accum_raw();
          EXPECT_EQ(got, one.download_accum_raw());
          EXPECT_EQ(got, ref.download_accum_raw());
          AccumBuffer cleared(device(), cfg);
          cleared.clear(0.125f);
          EXPECT_NE(got, cleared.download_accum_raw());  // the taps changed the storage
        }
  std::vector<const cl::Buffer*> nine(9, &df[0]);
  AccumConfig cfg;
  cfg.width = w;
  cfg.height = h;
  cfg.channels = c;
  AccumBuffer b(device(), cfg);
  EXPECT_THROW(b.accum_from_many(nine.data(), weights.data(), 9, false), std::invalid_argument);
}

// read_image_into, which resample reads with: an 8-bit file's stored bytes
// (read_image gives exactly k * (1/255.f) of them), a float file's floats as
// read_image gives them.
TEST(ResampleSequence, ReadIntoGivesStoredValues) {
  const std::string dir = temp_dir("resample_read_into");
  Image img(256, 2, 3);
  for (int k = 0; k < 256; ++k)
    for (int ch = 0; ch < 3; ++ch) {
      img.at(k, 0, ch) = static_cast<float>((k * (ch + 3)) % 256) / 255.0f;
      img.at(k, 1, ch) = -0.5f + k * 0.0123f + ch;
    }
  write_image(dir + "/a.png", img);
  write_image(dir + "/a.exr", img);
  std::vector<std::uint8_t> b;
  const ImageSpec sb = read_image_into(dir + "/a.png", [&](const ImageSpec& s, std::size_t bytes) {
    EXPECT_EQ(bytes, static_cast<std::size_t>(s.width) * s.height * s.channels);
    b.resize(bytes);
    return static_cast<void*>(b.data());
  });
  EXPECT_EQ(sb.bits, 8);
  EXPECT_FALSE(sb.is_float);
  const Image back8 = read_image(dir + "/a.png");
  ASSERT_EQ(b.size(), back8.pixels.size());
  for (int k = 0; k < 256; ++k) EXPECT_EQ(b[static_cast<std::size_t>(k) * 3 + 1], (k * 4) % 256) << k;
  for (std::size_t i = 0; i < b.size(); ++i) ASSERT_EQ(back8.pixels[i], unorm8_to_float(b[i])) << i;
  std::vector<float> f;
  const ImageSpec sf = read_image_into(dir + "/a.exr", [&](const ImageSpec&, std::size_t bytes) {
    f.resize(bytes / sizeof(float));
    return static_cast<void*>(f.data());
  });
  EXPECT_TRUE(sf.is_float);
  EXPECT_EQ(f, read_image(dir + "/a.exr").pixels);
  EXPECT_EQ(f, img.pixels);
}

// --- the command ---------------------------------------------------------------------

struct CliCase {
  const char* filter;
  double in_rate, out_rate;
  int channels;
  EdgeMode edges;
  bool eight_bit;
  std::int64_t frames;  // input frames 0..frames-1
};

// Writes the inputs, runs `accumcl resample`, and checks every output pixel
// against the weighted sum of the definition.
void check_cli_case(const CliCase& c, const std::string& name) {
  SCOPED_TRACE(name);
  const std::string dir = temp_dir("resample_" + name);
  const std::string ext = c.eight_bit ? ".png" : ".exr";
  const std::string in = dir + "/in.####" + ext, out = dir + "/out.####" + ext;
  std::map<std::int64_t, Image> frames;
  for (std::int64_t j = 0; j < c.frames; ++j) {
    write_image(frame_path(in, j), random_frame(13, 7, c.channels, j, c.eight_bit));
    frames[j] = read_image(frame_path(in, j));  // the values resample reads
  }
  char rates[128];
  std::snprintf(rates, sizeof rates, " --in-rate %g --out-rate %g", c.in_rate, c.out_rate);
  const auto r = run_cli("resample --in '" + in + "' --out '" + out + "'" + rates + " --filter " +
                         c.filter + " --edges " + to_string(c.edges) + " --quiet");
  ASSERT_EQ(r.status, 0) << r.err;

  const auto f = parse_filter(c.filter);
  RefSetup s{c.in_rate, c.out_rate, 0, c.frames - 1, {}, c.edges, false};
  // Expected output frames: centre k/out within [0, (frames-1)/in]; strict
  // keeps those whose whole support is inside.
  std::int64_t k_last = static_cast<std::int64_t>(std::floor((c.frames - 1) * c.out_rate / c.in_rate + 1e-9));
  std::vector<std::int64_t> expected;
  for (std::int64_t k = 0; k <= k_last; ++k) {
    bool complete = true;
    for (std::int64_t j = -1000; j < c.frames + 1000; ++j) {
      const double t = (j * c.out_rate - k * c.in_rate) / c.in_rate;
      if (std::abs(t) <= f->radius() && f->evaluate(t) != 0 && (j < 0 || j >= c.frames)) complete = false;
    }
    if (c.edges != EdgeMode::Strict || complete) expected.push_back(k);
  }
  ASSERT_FALSE(expected.empty());
  EXPECT_FALSE(fs::exists(frame_path(out, expected.back() + 1)));
  if (expected.front() > 0) {
    EXPECT_FALSE(fs::exists(frame_path(out, expected.front() - 1)));
  }
  int ties = 0, pixels = 0;
  for (std::int64_t k : expected) {
    const std::string path = frame_path(out, k);
    ASSERT_TRUE(fs::exists(path)) << path;
    const Image o = read_image(path);
    ASSERT_EQ(o.channels, c.channels);
    const auto ref = weighted_sum(reference_weights(*f, s, k), frames);
    for (std::size_t i = 0; i < ref.size(); ++i) {
      ++pixels;
      if (!c.eight_bit) {
        ASSERT_NEAR(o.pixels[i], ref[i], 1e-6) << path << " value " << i;
        continue;
      }
      // 8-bit: clamp and round to nearest. fp32 accumulation of n <= 40 terms
      // is within n * 2^-24 < 3e-6 of the double sum, i.e. 7e-4 of a level: the
      // level is exact unless the double sum lies that close to a half level.
      const double level = std::clamp(ref[i], 0.0, 1.0) * 255.0;
      const long expect = std::lround(std::floor(level + 0.5));
      const long got = std::lround(o.pixels[i] * 255.0f);
      if (std::abs(level - std::floor(level) - 0.5) < 1e-3) {
        ++ties;
        ASSERT_LE(std::abs(got - expect), 1) << path << " value " << i;
      } else {
        ASSERT_EQ(got, expect) << path << " value " << i << " level " << level;
      }
    }
  }
  EXPECT_LT(ties, pixels / 100 + 1);
}

TEST(ResampleCli, FloatIntegerRatio) {
  check_cli_case({"triangle", 96, 24, 3, EdgeMode::Renormalize, false, 23}, "f_int_tri");
}
TEST(ResampleCli, FloatNonIntegerRatioNegativeLobes) {
  check_cli_case({"catmull-rom:radius=1", 60, 24, 4, EdgeMode::Renormalize, false, 20}, "f_60_24_cr");
}
TEST(ResampleCli, FloatOneChannelClamp) {
  check_cli_case({"gaussian:sigma=0.3", 120, 25, 1, EdgeMode::Clamp, false, 26}, "f_120_25_g");
}
TEST(ResampleCli, FloatStrict) {
  check_cli_case({"triangle", 72, 24, 3, EdgeMode::Strict, false, 20}, "f_strict");
}
TEST(ResampleCli, EightBitIntegerRatio) {
  check_cli_case({"gaussian:sigma=0.5", 240, 24, 3, EdgeMode::Renormalize, true, 41}, "u8_240_24_g");
}
TEST(ResampleCli, EightBitNonIntegerRatioClampNegativeLobes) {
  check_cli_case({"catmull-rom", 60, 24, 4, EdgeMode::Clamp, true, 21}, "u8_60_24_cr");
}
TEST(ResampleCli, EightBitOneChannelStrict) {
  check_cli_case({"triangle", 120, 25, 1, EdgeMode::Strict, true, 30}, "u8_120_25_strict");
}

TEST(ResampleCli, MissingFrameIsAnErrorNamingIt) {
  const std::string dir = temp_dir("resample_missing");
  const std::string in = dir + "/in.####.exr", out = dir + "/out.####.exr";
  std::map<std::int64_t, Image> frames;
  for (std::int64_t j = 0; j < 17; ++j) {
    frames[j] = random_frame(4, 3, 3, j, false);
    if (j != 9) write_image(frame_path(in, j), frames[j]);
  }
  const std::string args = "resample --in '" + in + "' --out '" + out +
                           "' --in-rate 8 --out-rate 2 --filter triangle --quiet";
  auto r = run_cli(args);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("in.0009.exr"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(frame_path(out, 0)));
  // --allow-missing drops frame 9 and renormalises the outputs that used it.
  r = run_cli(args + " --allow-missing");
  ASSERT_EQ(r.status, 0) << r.err;
  RefSetup s{8, 2, 0, 16, {9}, EdgeMode::Renormalize, false};
  const auto f = parse_filter("triangle");
  frames.erase(9);
  for (std::int64_t k = 0; k <= 4; ++k) {
    const auto ref = weighted_sum(reference_weights(*f, s, k), frames);
    const Image o = read_image(frame_path(out, k));
    for (std::size_t i = 0; i < ref.size(); ++i) ASSERT_NEAR(o.pixels[i], ref[i], 1e-6) << k;
  }
}

TEST(ResampleCli, ExactNormalizeKeepsQuadratureWeights) {
  const std::string dir = temp_dir("resample_exact");
  const std::string in = dir + "/in.####.exr", out = dir + "/out.####.exr";
  for (std::int64_t j = 0; j <= 40; ++j) write_image(frame_path(in, j), Image(3, 2, 1, 0.25f));
  const auto r = run_cli("resample --in '" + in + "' --out '" + out +
                         "' --in-rate 100 --out-rate 10 --filter gaussian:sigma=0.3 --normalize exact --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  // A still sequence comes back scaled by the Riemann sum of h at spacing 0.1.
  const auto g = parse_filter("gaussian:sigma=0.3");
  double riemann = 0;
  for (int d = -9; d <= 9; ++d) riemann += g->evaluate(d / 10.0) / 10.0;
  const Image o = read_image(frame_path(out, 2));
  EXPECT_NEAR(o.pixels[0], 0.25 * riemann, 1e-6);
  EXPECT_GT(std::abs(riemann - 1.0), 1e-4);
}

// --exr-compression and --png-compression change the files, never the pixels.
TEST(ResampleCli, OutputCompressionKeepsPixels) {
  const std::string dir = temp_dir("resample_compression");
  const std::string in = dir + "/in.####.exr";
  for (std::int64_t j = 0; j < 6; ++j) {
    Image img(64, 32, 3);
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 64; ++x)
        for (int c = 0; c < 3; ++c) img.at(x, y, c) = 0.25f * c + (x + 2 * j > 40 ? 0.5f : 0.0f);
    write_image(frame_path(in, j), img);
  }
  const std::string base = "resample --in '" + in + "' --in-rate 6 --out-rate 2 --filter triangle --quiet ";
  std::map<std::string, Image> outs;
  for (const std::string c : {"", "none", "piz"}) {
    const std::string out = dir + "/e_" + (c.empty() ? "default" : c) + ".####.exr";
    const auto r = run_cli(base + "--out '" + out + "'" + (c.empty() ? "" : " --exr-compression " + c));
    ASSERT_EQ(r.status, 0) << c << ": " << r.err;
    outs[c] = read_image(frame_path(out, 1));
  }
  for (const auto& [c, img] : outs) EXPECT_EQ(img.pixels, outs.at("").pixels) << c;
  // Two flat areas per row: zip (the default) stores far less than none.
  EXPECT_LT(fs::file_size(frame_path(dir + "/e_default.####.exr", 1)),
            fs::file_size(frame_path(dir + "/e_none.####.exr", 1)) / 2);
  std::map<int, Image> pngs;
  for (int level : {-1, 0, 1}) {
    const std::string out = dir + "/p" + std::to_string(level) + ".####.png";
    const auto r = run_cli(base + "--out '" + out + "'" +
                           (level < 0 ? "" : " --png-compression " + std::to_string(level)));
    ASSERT_EQ(r.status, 0) << level << ": " << r.err;
    pngs[level] = read_image(frame_path(out, 1));
  }
  for (const auto& [level, img] : pngs) EXPECT_EQ(img.pixels, pngs.at(-1).pixels) << level;
}

TEST(ResampleCli, BadInputExitsTwoWithOneLine) {
  const std::string dir = temp_dir("resample_bad");
  const std::string in = dir + "/in.####.exr";
  for (std::int64_t j = 0; j < 4; ++j) write_image(frame_path(in, j), Image(2, 2, 3, 0.5f));
  write_image(dir + "/odd.0000.exr", Image(2, 2, 3, 0.5f));
  write_image(dir + "/odd.0001.exr", Image(3, 2, 3, 0.5f));
  const std::string base = "resample --in '" + in + "' --out '" + dir + "/o.####.exr' ";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {base + "--in-rate abc --out-rate 1 --filter box", "abc"},
      {base + "--in-rate 4 --out-rate 0 --filter box", "rate"},
      {base + "--in-rate 4 --out-rate 1 --filter wobble", "wobble"},
      {base + "--in-rate 4 --out-rate 1 --filter box --edges wrap", "wrap"},
      {base + "--in-rate 4 --out-rate 1 --filter box --normalize fancy", "fancy"},
      {base + "--in-rate 4 --out-rate 1 --filter box --accum fp8", "fp8"},
      {base + "--in-rate 4 --out-rate 1 --filter box --in-frames 9-3", "9-3"},
      {base + "--in-rate 4 --out-rate 1 --filter box --png-compression 12", "png-compression"},
      {base + "--in-rate 4 --out-rate 1 --filter box --exr-compression dwaa", "exr-compression"},
      {"resample --in '" + in + "' --out '" + dir + "/./in.%04d.exr' --in-rate 4 --out-rate 1 --filter box",
       "overwrite"},
      {base + "--in-rate 4 --out-rate 1", "--filter"},
      {"resample --in '" + dir + "/none.####.exr' --out '" + dir +
           "/o.####.exr' --in-rate 4 --out-rate 1 --filter box", "none.####.exr"},
      {"resample --in '" + in + "' --out '" + dir + "/o.exr' --in-rate 4 --out-rate 1 --filter box",
       "placeholder"},
      {"resample --in '" + in + "' --out '" + dir + "/o.####.xyz' --in-rate 4 --out-rate 1 --filter box",
       "xyz"},
      {"resample --in '" + dir + "/odd.####.exr' --out '" + dir +
           "/p.####.exr' --in-rate 2 --out-rate 2 --filter triangle", "odd.0001.exr"},
      {base + "--in-rate 4 --out-rate 1 --filter box:width=0.01 --out-frames 0-0 --shutter-offset 0.1",
       "support"},
  };
  for (const auto& [args, word] : cases) {
    const auto r = run_cli(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.err;
    EXPECT_NE(r.err.find(word), std::string::npos) << args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
  }
}

// Issue 12 #2: a wide placeholder (once cut by a 64-byte buffer, so that
// every output got one name) names each input and output frame apart, in
// --in and --out; one wider than kMaxFramePadding is refused naming the option.
TEST(ResampleCli, WidePaddingNamesEveryFrame) {
  const std::string dir = temp_dir("resample_padding");
  const std::string in = dir + "/in." + std::string(70, '#') + ".exr";
  for (std::int64_t j = 0; j < 8; ++j) write_image(frame_path(in, j), Image(2, 2, 1, 0.25f * (j % 4)));
  const std::string out = dir + "/out.%0100d.exr";
  const auto r = run_cli("resample --in '" + in + "' --out '" + out +
                         "' --in-rate 4 --out-rate 2 --filter box:width=0.5 --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  // Outputs 0..3 (centres at inputs 0, 2, 4, 6): each under its own 100-digit name.
  std::set<std::string> outs;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().rfind("out.", 0) == 0) outs.insert(e.path().filename().string());
  std::set<std::string> want;
  for (int k = 0; k <= 3; ++k) want.insert("out." + std::string(99, '0') + std::to_string(k) + ".exr");
  EXPECT_EQ(outs, want);
  const std::string max = std::to_string(kMaxFramePadding + 1);
  for (const auto& [option, args] : std::vector<std::pair<std::string, std::string>>{
           {"--in", "--in '" + dir + "/in.%0" + max + "d.exr' --out '" + dir + "/o.####.exr'"},
           {"--out", "--in '" + in + "' --out '" + dir + "/o." + std::string(kMaxFramePadding + 1, '#') + ".exr'"}}) {
    const auto bad = run_cli("resample " + args + " --in-rate 4 --out-rate 2 --filter box");
    EXPECT_EQ(bad.status, 2) << bad.err;
    EXPECT_EQ(bad.err.rfind("accumcl: " + option + ": ", 0), 0u) << bad.err;
    EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  }
}

// Issue 12 #6: --in-frames over the int64 range once probed every number on
// disk, --out-frames -1e9-1e9 ran out of memory, --shutter-offset 1e308
// overflowed a cast. Each range holds at most kMaxFramesPerCommand frames,
// each number at most kMaxFrameNumber, the offset at most kMaxShutterOffset,
// and the default outputs (rates far apart) and the span on disk are counted
// the same way: one line, exit 2, no output written.
TEST(ResampleCli, RangesAndOffsetsAreBounded) {
  const std::string dir = temp_dir("resample_bounds");
  const std::string in = dir + "/in.####.exr", out = dir + "/out/o.####.exr";
  for (std::int64_t j = 0; j < 4; ++j) write_image(frame_path(in, j), Image(2, 2, 1, 0.5f));
  const std::string base = "resample --in '" + in + "' --out '" + out + "' --filter box ";
  const std::string rates = "--in-rate 4 --out-rate 1 ";
  const std::string count = std::to_string(kMaxFramesPerCommand);
  struct Bad {
    std::string args, prefix, words;
  };
  const std::vector<Bad> bad = {
      {rates + "--in-frames -9223372036854775808-9223372036854775807", "--in-frames: ", "2^36"},
      {rates + "--in-frames 0-" + count, "--in-frames: ", "more than the " + count},
      {rates + "--out-frames -1000000000-1000000000", "--out-frames: ", "more than the " + count},
      {rates + "--out-frames 0-" + std::to_string(kMaxFrameNumber + 1), "--out-frames: ", "2^36"},
      {rates + "--shutter-offset 1e308", "--shutter-offset: ", "1000000"},
      {rates + "--shutter-offset -1e308", "--shutter-offset: ", "1000000"},
      {rates + "--shutter-offset 1000001", "--shutter-offset: ", "1000000"},
      {"--in-rate 1 --out-rate 1000000", "the default output frames", "more than the " + count},
      {"--in-rate 1e-300 --out-rate 1e300", "the input frames 0-3", "2^36"},
  };
  for (const Bad& b : bad) {
    const auto r = run_cli(base + b.args);
    EXPECT_EQ(r.status, 2) << b.args << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("accumcl: " + b.prefix, 0), 0u) << b.args << "\n" << r.err;
    EXPECT_NE(r.err.find(b.words), std::string::npos) << b.args << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << b.args << "\n" << r.err;
    EXPECT_FALSE(fs::exists(dir + "/out")) << b.args;
  }
  // Frames far apart on disk span more than the bound, missing ones included.
  const std::string sparse = dir + "/sp.####.exr";
  write_image(frame_path(sparse, 0), Image(2, 2, 1, 0.5f));
  write_image(frame_path(sparse, kMaxFramesPerCommand), Image(2, 2, 1, 0.5f));
  const auto r = run_cli("resample --in '" + sparse + "' --out '" + out + "' --filter box " + rates + "--allow-missing");
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("more than the " + count), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  // At the bounds: a million input frames looked for, the largest offset.
  const auto full = run_cli(base + rates + "--quiet --allow-missing --in-frames 0-" +
                            std::to_string(kMaxFramesPerCommand - 1) + " --out-frames 0-0");
  EXPECT_EQ(full.status, 0) << full.err;
  EXPECT_TRUE(fs::exists(frame_path(out, 0)));
  // Output k is centred on input frame (k + offset) * 4: with the offset at
  // -1e6, output 1e6 is centred on input 0.
  const auto far = run_cli(base + rates + "--quiet --shutter-offset -1000000 --out-frames 1000000-1000000");
  EXPECT_EQ(far.status, 0) << far.err;
  EXPECT_TRUE(fs::exists(frame_path(out, 1000000)));
  EXPECT_EQ(kMaxShutterOffset, 1e6);  // the bound the messages above name
}

// Option values are checked as in the other commands: one line
// "accumcl: --OPTION: ...", exit 2. --threads takes 1 to kMaxResampleThreads.
TEST(ResampleCli, OptionErrorsNameTheOption) {
  const std::string dir = temp_dir("resample_options");
  const std::string in = dir + "/in.####.exr";
  for (std::int64_t j = 0; j < 4; ++j) write_image(frame_path(in, j), Image(2, 2, 3, 0.5f));
  const std::string base =
      "resample --in '" + in + "' --out '" + dir + "/o.####.exr' --in-rate 4 --out-rate 1 --filter box ";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--threads 0", "--threads"},
      {"--threads 65", "--threads"},
      {"--threads -2", "--threads"},
      {"--threads two", "--threads"},
      {"--png-compression 10", "--png-compression"},
      {"--exr-compression dwaa", "--exr-compression"},
      {"--shutter-offset inf", "--shutter-offset"},
      {"--edges wrap", "--edges"},
      {"--normalize fancy", "--normalize"},
      {"--accum fp8", "--accum"},
      {"--in-frames 9-3", "--in-frames"},
      {"--out-frames x", "--out-frames"},
      {"--in-rate 0", "--in-rate"},
  };
  for (const auto& [extra, option] : cases) {
    const auto r = run_cli(base + extra);
    EXPECT_EQ(r.status, 2) << extra << "\n" << r.err;
    EXPECT_EQ(r.err.rfind("accumcl: " + option + ": ", 0), 0u) << extra << "\n" << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << extra << "\n" << r.err;
  }
  for (const int threads : {1, kMaxResampleThreads}) {
    const auto r = run_cli(base + "--quiet --threads " + std::to_string(threads));
    EXPECT_EQ(r.status, 0) << threads << ": " << r.err;
  }
}

TEST(ResampleThreads, RangeAndDefault) {
  EXPECT_EQ(resample_decode_threads(1), 1);
  EXPECT_EQ(resample_decode_threads(kMaxResampleThreads), kMaxResampleThreads);
  const int chosen = resample_decode_threads(0);
  EXPECT_GE(chosen, 2);
  EXPECT_LE(chosen, 8);
  for (const int bad : {-1, kMaxResampleThreads + 1}) EXPECT_THROW(resample_decode_threads(bad), InputError);
}

// docs/resample.md, "Streaming": at most 2 * --threads decoded frames are in
// flight in the decoder, the one being taken included, and the mixer gathers
// up to 7 more (a batch of 8 small frames); the summary reports the peak,
// which a sequence whose outputs close less often than every 8 frames
// reaches (16 -> 1: every 16 frames).
TEST(ResampleCli, DecodedFramesHeldAreTwiceTheThreadsAndABatch) {
  const std::string dir = temp_dir("resample_held");
  const std::string in = dir + "/in.####.exr";
  for (std::int64_t j = 0; j < 40; ++j) write_image(frame_path(in, j), random_frame(4, 3, 3, j, false));
  for (const int threads : {1, 3}) {
    const auto r = run_cli("resample --in '" + in + "' --out '" + dir + "/o" + std::to_string(threads) +
                           ".####.exr' --in-rate 16 --out-rate 1 --filter triangle --threads " +
                           std::to_string(threads));
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("at most " + std::to_string(2 * threads + 7) + " decoded frames held"), std::string::npos)
        << r.out;
  }
}

TEST(ResampleCli, SummaryAndQuiet) {
  const std::string dir = temp_dir("resample_summary");
  const std::string in = dir + "/in.####.png";
  for (std::int64_t j = 0; j < 8; ++j) write_image(frame_path(in, j), Image(2, 2, 3, 0.5f));
  auto r = run_cli("resample --in '" + in + "' --out '" + dir +
                   "/o.####.png' --in-rate 4 --out-rate 1 --filter box");
  ASSERT_EQ(r.status, 0) << r.err;
  // Box width 1 at 4 -> 1 fps: outputs 0 and 1 (centres at frames 0 and 4)
  // use frames 0..2 and 2..6; frame 7 feeds no output and is not read.
  EXPECT_NE(r.out.find("resampled 7 input frames (0-7 at 4 fps) into 2 output frames (0-1 at 1 fps)"),
            std::string::npos) << r.out;
  EXPECT_NE(r.out.find("output: " + dir + "/o.####.png"), std::string::npos) << r.out;
  EXPECT_EQ(r.err.find('\r'), std::string::npos);  // no progress when stderr is not a terminal
  r = run_cli("resample --in '" + in + "' --out '" + dir +
              "/q.####.png' --in-rate 4 --out-rate 1 --filter box --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.out, "");
  // --png-compression changes the encoding only.
  r = run_cli("resample --in '" + in + "' --out '" + dir +
              "/z.####.png' --in-rate 4 --out-rate 1 --filter box --quiet --png-compression 1");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(read_image(dir + "/z.0001.png").pixels, read_image(dir + "/q.0001.png").pixels);
  // No temporary file is left next to the outputs.
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

// --- the paper's fence -------------------------------------------------------------
//
// A fence (period 8 px, duty 0.5) moving 7 px per output frame: a box shutter
// leaves its fundamental (7/8 cycles per frame) at |sinc(7/8)| = 14% and it
// crawls backwards; a Gaussian (sigma 0.5) leaves 2%. The fence is rendered at
// 20x the frame rate with a box of one input frame (S grid passes per input
// frame), resampled to the output rate with the Gaussian, and compared with a
// direct Gaussian render of N = 61 * S passes (61 input frames lie in the
// Gaussian's support |t| <= 1.5).
//
// The bound, derived (docs/resample.md): every pixel value of either render is
// a positive-weight point quadrature Q = sum a_m f(t_m) of the same signal f
// (the spatially filtered fence at that pixel, in [0, 1], piecewise constant
// in t), whose samples sit at the midpoints of cells that tile the support.
// With q the piecewise-constant density a_m / |cell m| and g the Gaussian:
//   |Q - int g f| <= |Q - int q f| + |int (q - g) f|
//               <= max(a) * TV(f) / 2 + ||q - g||_1 / 2,
// the first because a midpoint sample misses at most half of each jump in its
// cell, the second because int (q - g) = 0 and |f - 1/2| <= 1/2. TV(f) is at
// most the number of slat edges a point crosses in the samples' time span T
// (edges every 4 px, travel 7 T px): ceil(7 T / 4) + 1. The two bounds add, plus
// 1e-5 for fp32 arithmetic.
class ResampleFence : public testing::DeviceTest {};

constexpr double kFenceV = 7.0;
constexpr int kFenceRatio = 20;
constexpr int kFenceS = 32;
constexpr int kFenceFrames = 6;  // output frames compared
constexpr int kFenceOffset = 40;  // input file number = input time + 40

Scene fence_scene(double velocity, int width, int height) {
  return testing::scene(width, height, {testing::fence(8, 0.5, {0.3, 0.0}, testing::velocity(velocity, 0.0))});
}

RenderOptions fence_options(const std::string& filter, std::int64_t samples) {
  RenderOptions o;
  o.filter = parse_filter(filter);
  o.schedule.samples = samples;  // weighted, grid: midpoints of equal cells
  o.schedule.spatial = parse_filter("gaussian:sigma=1");
  o.spatial_samples = 16;
  o.accum.channels = 1;
  o.fused = true;  // the same arithmetic as the multi-pass path, in one launch
  return o;
}

// ||q - g||_1 for the density q that is a_m / w on [c_m - w/2, c_m + w/2].
double l1_to_filter(const Filter& g, const std::vector<std::pair<double, double>>& cells, double w) {
  const double lo = std::min(-g.radius(), cells.front().first - w), hi = std::max(g.radius(), cells.back().first + w);
  const int n = 400000;
  const double dt = (hi - lo) / n;
  double l1 = 0;
  std::size_t m = 0;
  for (int i = 0; i < n; ++i) {
    const double t = lo + (i + 0.5) * dt;
    while (m < cells.size() && cells[m].first + w / 2 < t) ++m;
    double q = 0;
    if (m < cells.size() && std::abs(t - cells[m].first) <= w / 2) q = cells[m].second / w;
    l1 += std::abs(q - (std::abs(t) <= g.radius() ? g.evaluate(t) : 0.0)) * dt;
  }
  return l1;
}

// Output frame k as band k (top to bottom), each pixel scaled to zoom x rows
// px, values 0.4..0.6 stretched to 0..1 so that the residual contrast shows.
Image stack_rows(const std::vector<Image>& frames, int zoom, int rows) {
  Image out(frames[0].width * zoom, static_cast<int>(frames.size()) * rows, 1);
  for (std::size_t k = 0; k < frames.size(); ++k)
    for (int r = 0; r < rows; ++r)
      for (int x = 0; x < out.width; ++x)
        out.at(x, static_cast<int>(k) * rows + r, 0) = (frames[k].at(x / zoom, 0, 0) - 0.4f) / 0.2f;
  return out;
}

TEST_F(ResampleFence, BoxAt20xResampledMatchesDirectGaussian) {
  const int width = 96, height = 1;
  const std::string dir = temp_dir("resample_fence");
  const auto g = parse_filter("gaussian:sigma=0.5");
  ASSERT_EQ(g->radius(), 1.5);

  // 1. The oversampled render: input frame j (time j, in input frames) of the
  // fence moving 7/20 px per input frame, box of one input frame.
  {
    Renderer in(device(), fence_scene(kFenceV / kFenceRatio, width, height),
                fence_options("box:width=1", kFenceS));
    for (const SpatialSample& s : in.spatial_pattern()) ASSERT_GE(s.weight, 0.0);
    for (int j = -kFenceOffset; j <= kFenceRatio * (kFenceFrames - 1) + kFenceOffset; ++j)
      write_image(frame_path(dir + "/in.####.exr", j + kFenceOffset), in.render(j));
  }
  // 2. accumcl resample to the output rate. Output file k + 2 is output time k.
  const auto r = run_cli("resample --in '" + dir + "/in.####.exr' --in-rate 480 --out '" + dir +
                         "/rs.####.exr' --out-rate 24 --filter gaussian:sigma=0.5 --edges strict --quiet");
  ASSERT_EQ(r.status, 0) << r.err;
  // 3. The direct renders at the output rate, N = 61 S passes each.
  const std::int64_t n = 61 * kFenceS;
  Renderer direct(device(), fence_scene(kFenceV, width, height), fence_options("gaussian:sigma=0.5", n));
  Renderer box(device(), fence_scene(kFenceV, width, height), fence_options("box:width=1", n));

  // The bound.
  std::vector<std::pair<double, double>> cells_r, cells_d;  // (centre, weight), in output frames
  double sum_h = 0;
  for (int j = -kFenceRatio * 2; j <= kFenceRatio * 2; ++j) {
    const double t = static_cast<double>(j) / kFenceRatio;
    if (std::abs(t) <= 1.5 && g->evaluate(t) != 0) sum_h += g->evaluate(t);
  }
  double max_r = 0;
  for (int j = -kFenceRatio * 2; j <= kFenceRatio * 2; ++j) {
    const double t = static_cast<double>(j) / kFenceRatio;
    if (std::abs(t) > 1.5 || g->evaluate(t) == 0) continue;
    const double w = g->evaluate(t) / sum_h;
    for (int i = 0; i < kFenceS; ++i)
      cells_r.emplace_back(t + (-0.5 + (i + 0.5) / kFenceS) / kFenceRatio, w / kFenceS);
    max_r = std::max(max_r, w / kFenceS);
  }
  const Schedule sd = direct.schedule(0);
  ASSERT_EQ(sd.passes.size(), static_cast<std::size_t>(n));
  double max_d = 0;
  for (std::int64_t m = 0; m < n; ++m) {
    ASSERT_NEAR(sd.passes[m].t, -1.5 + 3.0 * (m + 0.5) / n, 1e-12);  // midpoints of equal cells
    cells_d.emplace_back(sd.passes[m].t, sd.passes[m].weight);
    max_d = std::max(max_d, sd.passes[m].weight);
  }
  const double span_r = cells_r.back().first - cells_r.front().first + 1.0 / (kFenceRatio * kFenceS);
  const double tv = std::ceil(kFenceV * std::max(span_r, 3.0) / 4.0) + 1.0;
  const double l1_r = l1_to_filter(*g, cells_r, 1.0 / (kFenceRatio * kFenceS));
  const double l1_d = l1_to_filter(*g, cells_d, 3.0 / n);
  const double bound = 0.5 * tv * (max_r + max_d) + 0.5 * (l1_r + l1_d) + 1e-5;

  double max_diff = 0, max_box_diff = 0;
  std::vector<Image> before, after, reference;
  for (int k = 0; k < kFenceFrames; ++k) {
    const Image rs = read_image(frame_path(dir + "/rs.####.exr", k + 2));
    const Image d = direct.render(k);
    const Image b = box.render(k);
    for (std::size_t i = 0; i < d.pixels.size(); ++i) {
      max_diff = std::max(max_diff, std::abs(static_cast<double>(rs.pixels[i]) - d.pixels[i]));
      max_box_diff = std::max(max_box_diff, std::abs(static_cast<double>(b.pixels[i]) - d.pixels[i]));
    }
    after.push_back(rs);
    reference.push_back(d);
    before.push_back(b);
  }
  RecordProperty("bound", std::to_string(bound));
  RecordProperty("max_difference", std::to_string(max_diff));
  std::printf("fence: max |resampled - direct| = %.5f, bound %.5f (TV %.0f, max a %.5f + %.5f, "
              "||q-g||_1 %.5f + %.5f); box shutter vs direct %.4f\n",
              max_diff, bound, tv, max_r, max_d, l1_r, l1_d, max_box_diff);
  EXPECT_LE(max_diff, bound);
  // The comparison can tell filters apart: the box shutter is outside the bound.
  EXPECT_GT(max_box_diff, bound);
  // Pictures for docs/resample.md: each output frame one band, top to bottom.
  write_image(dir + "/resample_before_box.png", stack_rows(before, 3, 24));
  write_image(dir + "/resample_after_gaussian.png", stack_rows(after, 3, 24));
  write_image(dir + "/resample_direct_gaussian.png", stack_rows(reference, 3, 24));
}

}  // namespace
}  // namespace accumcl
