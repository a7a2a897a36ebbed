// accumcl's snorm16 accumulation buffer with an unorm8 colour buffer against
// real Mesa: OSMesa's software glAccum (src/mesa/main/accum.c,
// RGBA_SNORM16) on the same random op sequences, compared bit for bit on the
// 8-bit results. Without OSMesa (libosmesa6-dev) the suite skips.
#include "accumcl/accum_buffer.hpp"
#include "device_fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>
#include <sstream>

#if ACCUMCL_HAVE_OSMESA
#include <GL/gl.h>
#include <GL/osmesa.h>
#endif

namespace accumcl {
namespace {

constexpr int kW = 24, kH = 16;

#if ACCUMCL_HAVE_OSMESA

// One OSMesa context with a 16-bit accumulation buffer over an RGBA8 frame.
class MesaAccum {
 public:
  explicit MesaAccum(int w = kW, int h = kH) : w_(w), h_(h), frame_(static_cast<std::size_t>(w) * h * 4, 0) {
    ctx_ = OSMesaCreateContextExt(OSMESA_RGBA, 0, 0, 16, nullptr);
    if (!ctx_) return;
    if (!OSMesaMakeCurrent(ctx_, frame_.data(), GL_UNSIGNED_BYTE, w_, h_)) {
      OSMesaDestroyContext(ctx_);
      ctx_ = nullptr;
      return;
    }
    glGetIntegerv(GL_ACCUM_RED_BITS, &accum_bits_);
    glDisable(GL_DITHER);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glViewport(0, 0, w_, h_);
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glOrtho(0, w_, 0, h_, -1, 1);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
  }
  ~MesaAccum() {
    if (ctx_) OSMesaDestroyContext(ctx_);
  }
  bool ok() const { return ctx_ != nullptr && accum_bits_ == 16; }
  int accum_bits() const { return accum_bits_; }

  void draw(const std::vector<std::uint8_t>& rgba) {
    const GLboolean scissor = glIsEnabled(GL_SCISSOR_TEST);
    glDisable(GL_SCISSOR_TEST);  // glDrawPixels is scissored; accumcl's upload is not
    glRasterPos2i(0, 0);
    glDrawPixels(w_, h_, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
    if (scissor) glEnable(GL_SCISSOR_TEST);
  }
  void scissor(const std::optional<Rect>& r) {
    if (r) {
      glEnable(GL_SCISSOR_TEST);
      glScissor(r->x, r->y, r->width, r->height);  // rows come back in the order drawn
    } else {
      glDisable(GL_SCISSOR_TEST);
    }
  }
  void clear(float v) {
    glClearAccum(v, v, v, v);
    glClear(GL_ACCUM_BUFFER_BIT);
  }
  void op(GLenum op, float v) { glAccum(op, v); }
  std::vector<std::uint8_t> read() {
    glFinish();
    std::vector<std::uint8_t> out(static_cast<std::size_t>(w_) * h_ * 4);
    glReadPixels(0, 0, w_, h_, GL_RGBA, GL_UNSIGNED_BYTE, out.data());
    return out;
  }
  GLenum error() { return glGetError(); }

 private:
  int w_, h_;
  OSMesaContext ctx_ = nullptr;
  GLint accum_bits_ = 0;
  std::vector<std::uint8_t> frame_;
};

Image bytes_to_image(const std::vector<std::uint8_t>& b, int w = kW, int h = kH) {
  Image im(w, h, 4);
  for (std::size_t i = 0; i < b.size(); ++i) im.pixels[i] = b[i] / 255.0f;
  return im;
}

std::vector<std::uint8_t> image_to_bytes(const Image& im) {
  std::vector<std::uint8_t> b(im.pixels.size());
  for (std::size_t i = 0; i < b.size(); ++i) b[i] = unorm8_from_float(im.pixels[i]);
  return b;
}

int first_difference(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
  for (std::size_t i = 0; i < a.size(); ++i)
    if (a[i] != b[i]) return static_cast<int>(i);
  return -1;
}

struct Step {
  enum Kind { Draw, Clear, Accum, Load, Add, Mult, Return, Scissor };
  Step(Kind k, float value = 0.0f) : kind(k), v(value) {}
  Kind kind;
  float v;
  std::optional<Rect> rect;
};

std::string describe(const std::vector<Step>& steps) {
  static const char* names[] = {"draw", "clear", "accum", "load", "add", "mult", "return", "scissor"};
  std::ostringstream s;
  for (const Step& st : steps) {
    s << names[st.kind];
    if (st.kind == Step::Scissor) {
      if (st.rect) s << ":" << st.rect->x << "," << st.rect->y << "," << st.rect->width << "x" << st.rect->height;
      else s << ":off";
    } else if (st.kind != Step::Draw) {
      s << ":" << st.v;
    }
    s << " ";
  }
  return s.str();
}

// Runs one random sequence on Mesa, on accumcl (device) and on the C++
// reference; the 8-bit colour buffers must agree after every RETURN.
void run_sequence(MesaAccum& mesa, std::mt19937& rng, int length, bool with_scissor) {
  AccumConfig cfg;
  cfg.width = kW;
  cfg.height = kH;
  cfg.channels = 4;
  cfg.color = ColorFormat::Unorm8;
  cfg.accum = AccumFormat::Snorm16;
  cfg.overflow = Overflow::Wrap;
  AccumBuffer dev(testing::shared_device(), cfg);
  ReferenceAccumBuffer ref(cfg);
  std::uniform_real_distribution<float> weight(-1.5f, 1.5f);
  std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_int_distribution<int> pick(0, 9);
  std::vector<Step> done;
  mesa.scissor(std::nullopt);

  auto draw = [&] {
    std::vector<std::uint8_t> rgba(static_cast<std::size_t>(kW) * kH * 4);
    for (auto& b : rgba) b = static_cast<std::uint8_t>(byte(rng));
    mesa.draw(rgba);
    const Image im = bytes_to_image(rgba);
    dev.upload_color(im);
    ref.upload_color(im);
    done.push_back({Step::Draw});
  };
  draw();
  const float c0 = unit(rng);
  mesa.clear(c0);
  dev.clear(c0);
  ref.clear(c0);
  done.push_back({Step::Clear, c0});

  for (int k = 0; k < length; ++k) {
    const int p = pick(rng);
    Step st{Step::Draw};
    switch (p) {
      case 0: draw(); continue;
      case 1: st = {Step::Clear, unit(rng)}; break;
      case 2: case 3: st = {Step::Accum, weight(rng)}; break;
      case 4: st = {Step::Load, weight(rng)}; break;
      case 5: st = {Step::Add, unit(rng)}; break;
      case 6: st = {Step::Mult, weight(rng)}; break;
      case 7: st = {Step::Return, weight(rng) * 1.5f}; break;
      case 8: {
        // A large RETURN scale magnifies the accumulator's low bits (small
        // values then land inside [0, 255] with a step of under one LSB).
        std::uniform_real_distribution<float> lg(std::log(0.5f), std::log(128.0f));
        st = {Step::Return, std::exp(lg(rng)) * ((rng() & 1) ? 1.0f : -1.0f)};
        break;
      }
      case 9:
        if (!with_scissor) {
          st = {Step::Accum, 1.0f};  // drives the sum past the int16 range: wrap-around
        } else {
          st = {Step::Scissor};
          if (rng() % 3 != 0) {
            const int x = static_cast<int>(rng() % kW), y = static_cast<int>(rng() % kH);
            st.rect = Rect{x, y, 1 + static_cast<int>(rng() % (kW - x)), 1 + static_cast<int>(rng() % (kH - y))};
          }
        }
        break;
    }
    done.push_back(st);
    switch (st.kind) {
      case Step::Clear: mesa.clear(st.v); dev.clear(st.v); ref.clear(st.v); break;
      case Step::Accum: mesa.op(GL_ACCUM, st.v); dev.accum(st.v); ref.accum(st.v); break;
      case Step::Load: mesa.op(GL_LOAD, st.v); dev.load(st.v); ref.load(st.v); break;
      case Step::Add: mesa.op(GL_ADD, st.v); dev.add(st.v); ref.add(st.v); break;
      case Step::Mult: mesa.op(GL_MULT, st.v); dev.mult(st.v); ref.mult(st.v); break;
      case Step::Return: mesa.op(GL_RETURN, st.v); dev.ret(st.v); ref.ret(st.v); break;
      case Step::Scissor: mesa.scissor(st.rect); dev.set_scissor(st.rect); ref.set_scissor(st.rect); break;
      case Step::Draw: break;
    }
    ASSERT_EQ(mesa.error(), static_cast<GLenum>(GL_NO_ERROR)) << describe(done);
    if (st.kind == Step::Return || k == length - 1) {
      if (st.kind != Step::Return) {  // end every sequence with a RETURN 1 over the whole frame
        mesa.scissor(std::nullopt);
        dev.set_scissor(std::nullopt);
        ref.set_scissor(std::nullopt);
        mesa.op(GL_RETURN, 1.0f);
        dev.ret(1.0f);
        ref.ret(1.0f);
        done.push_back({Step::Return, 1.0f});
      }
      const auto want = mesa.read();
      const auto got = image_to_bytes(dev.download_color());
      const auto model = image_to_bytes(ref.download_color());
      const int d = first_difference(want, got);
      ASSERT_EQ(d, -1) << "Mesa " << int(want[d]) << " vs accumcl " << int(got[d]) << " at byte " << d
                       << " after: " << describe(done);
      ASSERT_EQ(first_difference(want, model), -1) << "reference differs after: " << describe(done);
    }
  }
  // Probe the accumulator's low 8 bits: MULT 256 wraps a to (a mod 256)*256
  // (as int16), and RETURN +-32767/(255*256) writes that residue (split by
  // sign) as the byte value itself. One LSB of difference anywhere shows.
  mesa.scissor(std::nullopt);
  dev.set_scissor(std::nullopt);
  mesa.op(GL_MULT, 256.0f);
  dev.mult(256.0f);
  done.push_back({Step::Mult, 256.0f});
  for (float sign : {1.0f, -1.0f}) {
    const float v = sign * (32767.0f / (255.0f * 256.0f));
    mesa.op(GL_RETURN, v);
    dev.ret(v);
    done.push_back({Step::Return, v});
    const auto want = mesa.read();
    const auto got = image_to_bytes(dev.download_color());
    const int d = first_difference(want, got);
    ASSERT_EQ(d, -1) << "low-bit probe: Mesa " << int(want[d]) << " vs accumcl " << int(got[d])
                     << " at byte " << d << " after: " << describe(done);
  }
}

TEST(MesaOracle, RandomSequencesAreBitIdentical) {
  MesaAccum mesa;
  if (!mesa.ok())
    GTEST_SKIP() << "OSMesa gave no context with a 16-bit accumulation buffer (accum bits "
                 << mesa.accum_bits() << ")";
  std::mt19937 rng(20260613);
  for (int s = 0; s < 40; ++s) {
    SCOPED_TRACE("sequence " + std::to_string(s));
    run_sequence(mesa, rng, 30, /*with_scissor=*/s % 2 == 1);
    if (::testing::Test::HasFatalFailure()) return;
  }
}

TEST(MesaOracle, AveragingSubframesMatches) {
  // The motion-blur use: CLEAR 0, N x ACCUM 1/N of different frames, RETURN 1.
  MesaAccum mesa;
  if (!mesa.ok()) GTEST_SKIP() << "OSMesa gave no context with a 16-bit accumulation buffer";
  AccumConfig cfg{kW, kH, 4, ColorFormat::Unorm8, AccumFormat::Snorm16, Overflow::Wrap};
  std::mt19937 rng(11);
  for (int n : {2, 3, 4, 7, 16, 255}) {
    AccumBuffer dev(testing::shared_device(), cfg);
    mesa.scissor(std::nullopt);
    mesa.clear(0.0f);
    dev.clear(0.0f);
    for (int i = 0; i < n; ++i) {
      std::vector<std::uint8_t> rgba(static_cast<std::size_t>(kW) * kH * 4);
      for (auto& b : rgba) b = static_cast<std::uint8_t>(rng() & 0xff);
      mesa.draw(rgba);
      dev.upload_color(bytes_to_image(rgba));
      mesa.op(GL_ACCUM, 1.0f / n);
      dev.accum(1.0f / n);
    }
    mesa.op(GL_RETURN, 1.0f);
    dev.ret(1.0f);
    const auto want = mesa.read();
    const auto got = image_to_bytes(dev.download_color());
    const int d = first_difference(want, got);
    ASSERT_EQ(d, -1) << "N=" << n << ": Mesa " << int(want[d]) << " vs accumcl " << int(got[d]);
  }
}

TEST(MesaOracle, ReturnPacksEveryAccumulatorValueLikeMesa) {
  // LOAD 1 of byte a, then ACCUM 1/255 of byte b: 256 x 129 accumulator
  // values spread over [0, 32767 + 128]. 128x128 RGBA holds every (a, b)
  // pair; RETURN with several scales then packs them all to 8 bits.
  const int w = 128, h = 128;
  MesaAccum mesa(w, h);
  if (!mesa.ok()) GTEST_SKIP() << "OSMesa gave no context with a 16-bit accumulation buffer";
  AccumConfig cfg{w, h, 4, ColorFormat::Unorm8, AccumFormat::Snorm16, Overflow::Wrap};
  AccumBuffer dev(testing::shared_device(), cfg);
  std::vector<std::uint8_t> first(static_cast<std::size_t>(w) * h * 4), second(first.size());
  for (std::size_t i = 0; i < first.size(); ++i) {
    first[i] = static_cast<std::uint8_t>(i & 0xff);
    second[i] = static_cast<std::uint8_t>((i >> 8) & 0xff);
  }
  mesa.draw(first);
  dev.upload_color(bytes_to_image(first, w, h));
  mesa.op(GL_LOAD, 1.0f);
  dev.load(1.0f);
  mesa.draw(second);
  dev.upload_color(bytes_to_image(second, w, h));
  mesa.op(GL_ACCUM, 1.0f / 255.0f);
  dev.accum(1.0f / 255.0f);
  for (float v : {1.0f, 0.5f, 0.9f, 1.1f, 0.999f, 1.0f / 3.0f, 2.0f / 3.0f, 0.25f, 7.0f, 64.0f}) {
    mesa.op(GL_RETURN, v);
    dev.ret(v);
    const auto want = mesa.read();
    const auto got = image_to_bytes(dev.download_color());
    const int d = first_difference(want, got);
    ASSERT_EQ(d, -1) << "RETURN " << v << ": Mesa " << int(want[d]) << " vs accumcl " << int(got[d])
                     << " at byte " << d;
  }
}

#else

TEST(MesaOracle, RandomSequencesAreBitIdentical) {
  GTEST_SKIP() << "built without OSMesa (install libosmesa6-dev and reconfigure): "
                  "no comparison with Mesa's glAccum";
}

#endif

}  // namespace
}  // namespace accumcl
