// ReferenceAccumBuffer: the plain C++ model of kernels/accum_ops.cl, the same
// operations in the same order, on host memory. Compiled with
// -ffp-contract=off (CMakeLists.txt) so that no a*b+c becomes an FMA.
#include "accumcl/accum_buffer.hpp"

#include "accumcl/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace accumcl {
namespace detail {
std::vector<double> decode_accum(AccumFormat format, const std::uint8_t* raw, std::size_t n);
}

namespace {

// C's (int) conversion as x86's cvttss2si performs it (see accum_ops.cl).
std::int32_t trunc_i32(float x) {
  return (x >= -2147483648.0f && x < 2147483648.0f) ? static_cast<std::int32_t>(x) : INT32_MIN;
}

std::int16_t wrap16(std::int32_t v) {
  return static_cast<std::int16_t>(static_cast<std::uint16_t>(static_cast<std::uint32_t>(v)));
}

std::int16_t to_i16(float x, Overflow o) {
  if (o == Overflow::Wrap) return wrap16(trunc_i32(x));
  if (std::isnan(x)) return 0;
  if (x >= 32767.0f) return 32767;
  if (x <= -32768.0f) return -32768;
  return static_cast<std::int16_t>(static_cast<std::int32_t>(x));
}

std::int16_t fit_i16(std::int32_t v, Overflow o) {
  if (o == Overflow::Wrap) return wrap16(v);
  return static_cast<std::int16_t>(std::clamp<std::int32_t>(v, -32768, 32767));
}

struct TwoSum {
  float s, e;
};

TwoSum two_sum(float a, float b) {
  const float s = a + b;
  const float bv = s - a;
  const float av = s - bv;
  return {s, (a - av) + (b - bv)};
}

void fp32c_add(float* pair, float p, float ep) {
  const TwoSum st = two_sum(pair[0], p);
  const float l = pair[1] + (st.e + ep);
  const TwoSum r = two_sum(st.s, l);
  // On overflow TwoSum's error term is inf - inf: keep the infinity, no NaN.
  pair[0] = std::isfinite(st.s) ? r.s : st.s;
  pair[1] = std::isfinite(st.s) ? r.e : 0.0f;
}

float clear_value(float v) {
  if (std::isnan(v)) return 0.0f;
  return std::clamp(v, -1.0f, 1.0f);
}

}  // namespace

ReferenceAccumBuffer::ReferenceAccumBuffer(const AccumConfig& config) : config_(config) {
  if (config.width <= 0 || config.height <= 0 || config.channels < 1 || config.channels > 4)
    throw InputError("reference accumulation buffer: bad size or channel count");
  const std::size_t n = static_cast<std::size_t>(config.width) * config.height * config.channels;
  if (config.color == ColorFormat::Fp32) color_f_.assign(n, 0.0f);
  else color_u8_.assign(n, 0);
  switch (config.accum) {
    case AccumFormat::Fp32: acc_f32_.assign(n, 0.0f); break;
    case AccumFormat::Fp32c: acc_f32_.assign(2 * n, 0.0f); break;
    case AccumFormat::Fp64: acc_f64_.assign(n, 0.0); break;
    case AccumFormat::Fp16: acc_f16_.assign(n, 0); break;
    case AccumFormat::Snorm16: acc_s16_.assign(n, 0); break;
  }
}

void ReferenceAccumBuffer::upload_color(const Image& image) {
  if (image.width != config_.width || image.height != config_.height ||
      image.channels != config_.channels)
    throw InputError("colour image does not match the reference buffer's size");
  if (config_.color == ColorFormat::Fp32) {
    color_f_ = image.pixels;
  } else {
    for (std::size_t i = 0; i < color_u8_.size(); ++i)
      color_u8_[i] = unorm8_from_float(image.pixels[i]);
  }
}

Image ReferenceAccumBuffer::download_color() const {
  Image out(config_.width, config_.height, config_.channels);
  if (config_.color == ColorFormat::Fp32) out.pixels = color_f_;
  else
    for (std::size_t i = 0; i < color_u8_.size(); ++i) out.pixels[i] = unorm8_to_float(color_u8_[i]);
  return out;
}

std::vector<std::uint8_t> ReferenceAccumBuffer::download_accum_raw() const {
  const std::uint8_t* p = nullptr;
  std::size_t bytes = 0;
  switch (config_.accum) {
    case AccumFormat::Fp32:
    case AccumFormat::Fp32c:
      p = reinterpret_cast<const std::uint8_t*>(acc_f32_.data());
      bytes = acc_f32_.size() * 4;
      break;
    case AccumFormat::Fp64:
      p = reinterpret_cast<const std::uint8_t*>(acc_f64_.data());
      bytes = acc_f64_.size() * 8;
      break;
    case AccumFormat::Fp16:
      p = reinterpret_cast<const std::uint8_t*>(acc_f16_.data());
      bytes = acc_f16_.size() * 2;
      break;
    case AccumFormat::Snorm16:
      p = reinterpret_cast<const std::uint8_t*>(acc_s16_.data());
      bytes = acc_s16_.size() * 2;
      break;
  }
  return std::vector<std::uint8_t>(p, p + bytes);
}

std::vector<double> ReferenceAccumBuffer::download_accum() const {
  const std::vector<std::uint8_t> raw = download_accum_raw();
  const std::size_t n = static_cast<std::size_t>(config_.width) * config_.height * config_.channels;
  return detail::decode_accum(config_.accum, raw.data(), n);
}

void ReferenceAccumBuffer::set_scissor(std::optional<Rect> rect) { scissor_ = rect; }

template <class Op>
void ReferenceAccumBuffer::for_each_in_rect(Op op) {
  const Rect r = op_rect(scissor_, config_.width, config_.height);
  const int x0 = r.x, y0 = r.y, x1 = r.x + r.width, y1 = r.y + r.height;
  const std::size_t c = static_cast<std::size_t>(config_.channels);
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x)
      for (std::size_t k = 0; k < c; ++k)
        op((static_cast<std::size_t>(y) * config_.width + x) * c + k);
}

float ReferenceAccumBuffer::color_at(std::size_t i) const {
  return config_.color == ColorFormat::Fp32 ? color_f_[i] : unorm8_to_float(color_u8_[i]);
}

void ReferenceAccumBuffer::clear(float value) {
  const float v = clear_value(value);
  switch (config_.accum) {
    case AccumFormat::Fp32: for_each_in_rect([&](std::size_t i) { acc_f32_[i] = v; }); break;
    case AccumFormat::Fp64: for_each_in_rect([&](std::size_t i) { acc_f64_[i] = v; }); break;
    case AccumFormat::Fp32c:
      for_each_in_rect([&](std::size_t i) {
        acc_f32_[2 * i] = v;
        acc_f32_[2 * i + 1] = 0.0f;
      });
      break;
    case AccumFormat::Fp16: {
      const std::uint16_t h = float_to_half(v);
      for_each_in_rect([&](std::size_t i) { acc_f16_[i] = h; });
      break;
    }
    case AccumFormat::Snorm16: {
      // Mesa's FLOAT_TO_SHORT: C integer division truncates toward zero.
      const auto s = static_cast<std::int16_t>((static_cast<std::int32_t>(65535.0f * v) - 1) / 2);
      for_each_in_rect([&](std::size_t i) { acc_s16_[i] = s; });
      break;
    }
  }
}

void ReferenceAccumBuffer::accum(float w) {
  if (w == 0.0f) return;  // as Mesa: ACCUM 0 is not run
  const Overflow o = config_.overflow;
  switch (config_.accum) {
    case AccumFormat::Fp32:
      for_each_in_rect([&](std::size_t i) { acc_f32_[i] = acc_f32_[i] + w * color_at(i); });
      break;
    case AccumFormat::Fp64:
      for_each_in_rect([&](std::size_t i) {
        acc_f64_[i] = acc_f64_[i] + static_cast<double>(w) * static_cast<double>(color_at(i));
      });
      break;
    case AccumFormat::Fp32c:
      for_each_in_rect([&](std::size_t i) {
        const float c = color_at(i);
        const float p = w * c;
        fp32c_add(&acc_f32_[2 * i], p, std::fma(w, c, -p));
      });
      break;
    case AccumFormat::Fp16:
      for_each_in_rect([&](std::size_t i) {
        acc_f16_[i] = float_to_half(half_to_float(acc_f16_[i]) + w * color_at(i));
      });
      break;
    case AccumFormat::Snorm16: {
      const float scale = w * 32767.0f;
      for_each_in_rect([&](std::size_t i) {
        acc_s16_[i] = fit_i16(static_cast<std::int32_t>(acc_s16_[i]) +
                                  static_cast<std::int32_t>(to_i16(color_at(i) * scale, o)),
                              o);
      });
      break;
    }
  }
}

void ReferenceAccumBuffer::load(float w) {
  const Overflow o = config_.overflow;
  switch (config_.accum) {
    case AccumFormat::Fp32:
      for_each_in_rect([&](std::size_t i) { acc_f32_[i] = w * color_at(i); });
      break;
    case AccumFormat::Fp64:
      for_each_in_rect([&](std::size_t i) {
        acc_f64_[i] = static_cast<double>(w) * static_cast<double>(color_at(i));
      });
      break;
    case AccumFormat::Fp32c:
      for_each_in_rect([&](std::size_t i) {
        const float c = color_at(i);
        const float p = w * c;
        acc_f32_[2 * i] = p;
        acc_f32_[2 * i + 1] = std::isfinite(p) ? std::fma(w, c, -p) : 0.0f;
      });
      break;
    case AccumFormat::Fp16:
      for_each_in_rect([&](std::size_t i) { acc_f16_[i] = float_to_half(w * color_at(i)); });
      break;
    case AccumFormat::Snorm16: {
      const float scale = w * 32767.0f;
      for_each_in_rect([&](std::size_t i) { acc_s16_[i] = to_i16(color_at(i) * scale, o); });
      break;
    }
  }
}

void ReferenceAccumBuffer::add(float v) {
  if (v == 0.0f) return;  // as Mesa
  const Overflow o = config_.overflow;
  switch (config_.accum) {
    case AccumFormat::Fp32: for_each_in_rect([&](std::size_t i) { acc_f32_[i] = acc_f32_[i] + v; }); break;
    case AccumFormat::Fp64:
      for_each_in_rect([&](std::size_t i) { acc_f64_[i] = acc_f64_[i] + static_cast<double>(v); });
      break;
    case AccumFormat::Fp32c: for_each_in_rect([&](std::size_t i) { fp32c_add(&acc_f32_[2 * i], v, 0.0f); }); break;
    case AccumFormat::Fp16:
      for_each_in_rect([&](std::size_t i) { acc_f16_[i] = float_to_half(half_to_float(acc_f16_[i]) + v); });
      break;
    case AccumFormat::Snorm16: {
      const std::int32_t incr = to_i16(v * 32767.0f, o);
      for_each_in_rect([&](std::size_t i) {
        acc_s16_[i] = fit_i16(static_cast<std::int32_t>(acc_s16_[i]) + incr, o);
      });
      break;
    }
  }
}

void ReferenceAccumBuffer::mult(float v) {
  if (v == 1.0f) return;  // as Mesa
  const Overflow o = config_.overflow;
  switch (config_.accum) {
    case AccumFormat::Fp32: for_each_in_rect([&](std::size_t i) { acc_f32_[i] = acc_f32_[i] * v; }); break;
    case AccumFormat::Fp64:
      for_each_in_rect([&](std::size_t i) { acc_f64_[i] = acc_f64_[i] * static_cast<double>(v); });
      break;
    case AccumFormat::Fp32c:
      for_each_in_rect([&](std::size_t i) {
        const float hi = acc_f32_[2 * i];
        const float lo = acc_f32_[2 * i + 1];
        const float p = hi * v;
        const float ep = std::fma(hi, v, -p);
        const TwoSum r = two_sum(p, lo * v + ep);
        acc_f32_[2 * i] = std::isfinite(p) ? r.s : p;
        acc_f32_[2 * i + 1] = std::isfinite(p) ? r.e : 0.0f;
      });
      break;
    case AccumFormat::Fp16:
      for_each_in_rect([&](std::size_t i) { acc_f16_[i] = float_to_half(half_to_float(acc_f16_[i]) * v); });
      break;
    case AccumFormat::Snorm16:
      for_each_in_rect([&](std::size_t i) {
        acc_s16_[i] = to_i16(static_cast<float>(acc_s16_[i]) * v, o);
      });
      break;
  }
}

void ReferenceAccumBuffer::ret(float value) {
  const float scale = accum_return_scale(config_.accum, value);
  auto store = [&](std::size_t i, float r) {
    if (config_.color == ColorFormat::Fp32) color_f_[i] = r;
    else color_u8_[i] = unorm8_from_float(r);
  };
  switch (config_.accum) {
    case AccumFormat::Fp32: for_each_in_rect([&](std::size_t i) { store(i, acc_f32_[i] * scale); }); break;
    case AccumFormat::Fp64:
      for_each_in_rect([&](std::size_t i) {
        store(i, static_cast<float>(acc_f64_[i] * static_cast<double>(scale)));
      });
      break;
    case AccumFormat::Fp32c:
      for_each_in_rect([&](std::size_t i) { store(i, (acc_f32_[2 * i] + acc_f32_[2 * i + 1]) * scale); });
      break;
    case AccumFormat::Fp16:
      for_each_in_rect([&](std::size_t i) { store(i, half_to_float(acc_f16_[i]) * scale); });
      break;
    case AccumFormat::Snorm16:
      for_each_in_rect([&](std::size_t i) { store(i, static_cast<float>(acc_s16_[i]) * scale); });
      break;
  }
}

}  // namespace accumcl
