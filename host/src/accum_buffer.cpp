// The emulated accumulation buffer on the OpenCL device: format parsing, the
// shared colour conversions, and AccumBuffer, whose ops run kernels/accum.cl.
// Compiled with -ffp-contract=off (CMakeLists.txt): the conversions must equal
// the kernels' bit for bit.
#include "accumcl/accum_buffer.hpp"

#include "accumcl/error.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

namespace accumcl {

ColorFormat parse_color_format(std::string_view s) {
  if (s == "fp32") return ColorFormat::Fp32;
  if (s == "unorm8") return ColorFormat::Unorm8;
  throw InputError("unknown colour format '" + std::string(s) + "' (expected fp32 or unorm8)");
}

AccumFormat parse_accum_format(std::string_view s) {
  if (s == "fp32") return AccumFormat::Fp32;
  if (s == "fp64") return AccumFormat::Fp64;
  if (s == "fp32c") return AccumFormat::Fp32c;
  if (s == "fp16") return AccumFormat::Fp16;
  if (s == "snorm16") return AccumFormat::Snorm16;
  throw InputError("unknown accumulation format '" + std::string(s) +
                   "' (expected fp32, fp64, fp32c, fp16 or snorm16)");
}

Overflow parse_overflow(std::string_view s) {
  if (s == "wrap") return Overflow::Wrap;
  if (s == "saturate") return Overflow::Saturate;
  throw InputError("unknown overflow policy '" + std::string(s) + "' (expected wrap or saturate)");
}

std::string to_string(ColorFormat f) { return f == ColorFormat::Fp32 ? "fp32" : "unorm8"; }

std::string to_string(AccumFormat f) {
  switch (f) {
    case AccumFormat::Fp32: return "fp32";
    case AccumFormat::Fp64: return "fp64";
    case AccumFormat::Fp32c: return "fp32c";
    case AccumFormat::Fp16: return "fp16";
    case AccumFormat::Snorm16: return "snorm16";
  }
  return "?";
}

std::string to_string(Overflow o) { return o == Overflow::Wrap ? "wrap" : "saturate"; }

std::string accum_build_options(const AccumConfig& config) {
  std::string o;
  switch (config.accum) {
    case AccumFormat::Fp32: o = "-DACC_FMT_FP32"; break;
    case AccumFormat::Fp64: o = "-DACC_FMT_FP64"; break;
    case AccumFormat::Fp32c: o = "-DACC_FMT_FP32C"; break;
    case AccumFormat::Fp16: o = "-DACC_FMT_FP16"; break;
    case AccumFormat::Snorm16: o = "-DACC_FMT_SNORM16"; break;
  }
  if (config.color == ColorFormat::Unorm8) o += " -DACC_COLOR_UNORM8";
  if (config.overflow == Overflow::Saturate) o += " -DACC_OVERFLOW_SATURATE";
  return o;
}

std::size_t accum_bytes_per_element(AccumFormat format) {
  switch (format) {
    case AccumFormat::Fp32: return 4;
    case AccumFormat::Fp64: return 8;
    case AccumFormat::Fp32c: return 8;
    case AccumFormat::Fp16: return 2;
    case AccumFormat::Snorm16: return 2;
  }
  return 4;
}

float accum_return_scale(AccumFormat format, float value) {
  return format == AccumFormat::Snorm16 ? value / 32767.0f : value;
}

std::uint8_t unorm8_from_float(float v) {
  if (!(v > 0.0f)) return 0;
  if (v >= 1.0f) return 255;
  const float t = v * (255.0f / 256.0f) + 32768.0f;
  return static_cast<std::uint8_t>(std::bit_cast<std::uint32_t>(t) & 0xffu);
}

float unorm8_to_float(std::uint8_t k) { return static_cast<float>(k) * (1.0f / 255.0f); }

std::uint16_t float_to_half(float v) {
  const std::uint32_t x = std::bit_cast<std::uint32_t>(v);
  const auto sign = static_cast<std::uint16_t>((x >> 16) & 0x8000u);
  const std::uint32_t ax = x & 0x7fffffffu;
  if (ax >= 0x7f800000u) return sign | (ax == 0x7f800000u ? 0x7c00u : 0x7e00u);  // inf, NaN
  const std::uint32_t e = ax >> 23;  // biased float exponent
  if (e >= 143) return sign | 0x7c00u;  // >= 2^16: infinity
  std::uint32_t mant = (ax & 0x7fffffu) | 0x800000u;
  std::uint32_t q, shift;
  if (e >= 113) {  // a normal half: exponent e - 112, 10 mantissa bits
    q = ((e - 112) << 10) | ((mant >> 13) & 0x3ffu);
    shift = 13;
  } else {  // a subnormal half, in units of 2^-24 (or zero)
    if (e < 102) return sign;  // below 2^-25: rounds to zero
    shift = 126 - e;           // 14 .. 24
    q = mant >> shift;
  }
  const std::uint32_t rem = mant & ((1u << shift) - 1u);
  const std::uint32_t half = 1u << (shift - 1);
  if (rem > half || (rem == half && (q & 1u))) ++q;  // carries into the exponent as it should
  return static_cast<std::uint16_t>(sign | q);
}

float half_to_float(std::uint16_t h) {
  const std::uint32_t sign = (static_cast<std::uint32_t>(h) & 0x8000u) << 16;
  const std::uint32_t e = (h >> 10) & 0x1fu;
  const std::uint32_t m = h & 0x3ffu;
  if (e == 0) {
    const float f = std::ldexp(static_cast<float>(m), -24);
    return sign ? -f : f;
  }
  if (e == 31) return std::bit_cast<float>(sign | 0x7f800000u | (m << 13));
  return std::bit_cast<float>(sign | ((e + 112) << 23) | (m << 13));
}

// ---- AccumBuffer -------------------------------------------------------------

namespace {

void check_config(const AccumConfig& c) {
  if (c.width <= 0 || c.height <= 0)
    throw InputError("accumulation buffer: size " + std::to_string(c.width) + "x" +
                     std::to_string(c.height) + " must be positive");
  if (c.channels < 1 || c.channels > 4)
    throw InputError("accumulation buffer: " + std::to_string(c.channels) +
                     " channels (expected 1 to 4)");
  const double n = static_cast<double>(c.width) * c.height * c.channels;
  if (n >= 4294967295.0)
    throw InputError("accumulation buffer: " + std::to_string(c.width) + "x" +
                     std::to_string(c.height) + "x" + std::to_string(c.channels) +
                     " elements is too large");
}

std::size_t color_bytes(ColorFormat f) { return f == ColorFormat::Fp32 ? 4 : 1; }

float clear_value(float v) {
  if (std::isnan(v)) return 0.0f;
  return std::clamp(v, -1.0f, 1.0f);  // glClearAccum clamps to [-1, 1]
}

}  // namespace

AccumBuffer::AccumBuffer(const Device& device, const AccumConfig& config)
    : device_(device), config_(config) {
  check_config(config);
  if (config.accum == AccumFormat::Fp64 && !device.info().fp64)
    throw DeviceError("--accum fp64: device '" + device.info().name + "' has no cl_khr_fp64");
  elements_ = static_cast<std::size_t>(config.width) * config.height * config.channels;
  color_ = cl::Buffer(device_.context(), CL_MEM_READ_WRITE, elements_ * color_bytes(config.color));
  accum_ = cl::Buffer(device_.context(), CL_MEM_READ_WRITE,
                      elements_ * accum_bytes_per_element(config.accum));
  program_ = device_.program({"accum_ops.cl", "accum.cl"}, accum_build_options(config));
  k_clear_ = cl::Kernel(program_, "accum_clear");
  k_accum_ = cl::Kernel(program_, "accum_accum");
  k_load_ = cl::Kernel(program_, "accum_load");
  k_add_ = cl::Kernel(program_, "accum_add");
  k_mult_ = cl::Kernel(program_, "accum_mult");
  k_return_ = cl::Kernel(program_, "accum_return");
  k_accum_from_unorm8_ = cl::Kernel(program_, "accum_accum_from_unorm8");
  for (std::size_t n = 1; n <= kManyTaps; ++n) {
    k_accum_from_many_[n - 1] = cl::Kernel(program_, ("accum_accum_from_many_" + std::to_string(n)).c_str());
    k_accum_from_many_unorm8_[n - 1] =
        cl::Kernel(program_, ("accum_accum_from_many_unorm8_" + std::to_string(n)).c_str());
  }
  const cl_uchar zero = 0;
  device_.queue().enqueueFillBuffer(color_, zero, 0, elements_ * color_bytes(config.color));
  device_.queue().enqueueFillBuffer(accum_, zero, 0,
                                    elements_ * accum_bytes_per_element(config.accum));
}

void write_color_buffer(const cl::CommandQueue& queue, const cl::Buffer& buffer, ColorFormat format,
                        const Image& image) {
  const std::size_t n = image.pixels.size();
  if (format == ColorFormat::Fp32) {
    queue.enqueueWriteBuffer(buffer, CL_TRUE, 0, n * sizeof(float), image.pixels.data());
  } else {
    std::vector<std::uint8_t> q(n);
    for (std::size_t i = 0; i < n; ++i) q[i] = unorm8_from_float(image.pixels[i]);
    queue.enqueueWriteBuffer(buffer, CL_TRUE, 0, n, q.data());
  }
}

void read_color_buffer(const cl::CommandQueue& queue, const cl::Buffer& buffer, ColorFormat format,
                       Image& image) {
  const std::size_t n = image.pixels.size();
  if (format == ColorFormat::Fp32) {
    queue.enqueueReadBuffer(buffer, CL_TRUE, 0, n * sizeof(float), image.pixels.data());
  } else {
    std::vector<std::uint8_t> q(n);
    queue.enqueueReadBuffer(buffer, CL_TRUE, 0, n, q.data());
    for (std::size_t i = 0; i < n; ++i) image.pixels[i] = unorm8_to_float(q[i]);
  }
}

void AccumBuffer::upload_color(const Image& image) {
  if (image.width != config_.width || image.height != config_.height ||
      image.channels != config_.channels)
    throw InputError("colour image " + std::to_string(image.width) + "x" +
                     std::to_string(image.height) + "x" + std::to_string(image.channels) +
                     " does not match the buffer's " + std::to_string(config_.width) + "x" +
                     std::to_string(config_.height) + "x" + std::to_string(config_.channels));
  write_color_buffer(device_.queue(), color_, config_.color, image);
}

FusedBinding AccumBuffer::fused_binding() const {
  return {FusedBinding::Kernel::Accum, &accum_, &color_, accum_return_scale(config_.accum, 1.0f)};
}

Image AccumBuffer::download_color() const {
  Image out(config_.width, config_.height, config_.channels);
  read_color_buffer(device_.queue(), color_, config_.color, out);
  return out;
}

std::vector<std::uint8_t> AccumBuffer::download_accum_raw() const {
  std::vector<std::uint8_t> raw(elements_ * accum_bytes_per_element(config_.accum));
  device_.queue().enqueueReadBuffer(accum_, CL_TRUE, 0, raw.size(), raw.data());
  return raw;
}

void AccumBuffer::upload_accum_raw(const std::vector<std::uint8_t>& raw) {
  if (raw.size() != elements_ * accum_bytes_per_element(config_.accum))
    throw std::invalid_argument("AccumBuffer::upload_accum_raw: " + std::to_string(raw.size()) +
                                " bytes for a buffer of " +
                                std::to_string(elements_ * accum_bytes_per_element(config_.accum)));
  device_.queue().enqueueWriteBuffer(accum_, CL_TRUE, 0, raw.size(), raw.data());
}

void check_accum_split(const AccumConfig& config) {
  switch (config.accum) {
    case AccumFormat::Fp32:
    case AccumFormat::Fp64: return;
    case AccumFormat::Snorm16:
      if (config.overflow == Overflow::Wrap) return;
      throw InputError("--overflow saturate clamps each rank's partial sum, so the partial sums "
                       "would not add up to one buffer's: use --overflow wrap (Mesa's) or --split "
                       "frames");
    case AccumFormat::Fp16:
    case AccumFormat::Fp32c: break;
  }
  throw InputError("--accum " + to_string(config.accum) +
                   ": partial sums of this format carry rounding state one addition does not "
                   "combine; use fp32, fp64 or snorm16, or --split frames");
}

namespace {
template <class T>
void add_elements(std::vector<std::uint8_t>& sum, const std::vector<std::uint8_t>& part) {
  for (std::size_t at = 0; at < sum.size(); at += sizeof(T)) {
    T a, b;
    std::memcpy(&a, sum.data() + at, sizeof(T));
    std::memcpy(&b, part.data() + at, sizeof(T));
    a = static_cast<T>(a + b);
    std::memcpy(sum.data() + at, &a, sizeof(T));
  }
}
}  // namespace

void add_accum_raw(const AccumConfig& config, std::vector<std::uint8_t>& sum,
                   const std::vector<std::uint8_t>& part) {
  check_accum_split(config);
  if (sum.size() != part.size())
    throw std::invalid_argument("add_accum_raw: buffers of " + std::to_string(sum.size()) +
                                " and " + std::to_string(part.size()) + " bytes");
  switch (config.accum) {
    case AccumFormat::Fp32: add_elements<float>(sum, part); break;
    case AccumFormat::Fp64: add_elements<double>(sum, part); break;
    // int16 wraps as Mesa's per-pass additions do: modulo 2^16, in uint16.
    case AccumFormat::Snorm16: add_elements<std::uint16_t>(sum, part); break;
    default: break;
  }
}

namespace detail {
// Decodes raw accumulation storage into colour units (shared with the reference).
std::vector<double> decode_accum(AccumFormat format, const std::uint8_t* raw, std::size_t n) {
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    switch (format) {
      case AccumFormat::Fp32: {
        float f;
        std::memcpy(&f, raw + 4 * i, 4);
        out[i] = f;
        break;
      }
      case AccumFormat::Fp64: std::memcpy(&out[i], raw + 8 * i, 8); break;
      case AccumFormat::Fp32c: {
        float p[2];
        std::memcpy(p, raw + 8 * i, 8);
        out[i] = static_cast<double>(p[0]) + static_cast<double>(p[1]);
        break;
      }
      case AccumFormat::Fp16: {
        std::uint16_t h;
        std::memcpy(&h, raw + 2 * i, 2);
        out[i] = half_to_float(h);
        break;
      }
      case AccumFormat::Snorm16: {
        std::int16_t s;
        std::memcpy(&s, raw + 2 * i, 2);
        out[i] = s / 32767.0;
        break;
      }
    }
  }
  return out;
}
}  // namespace detail

std::vector<double> AccumBuffer::download_accum() const {
  const std::vector<std::uint8_t> raw = download_accum_raw();
  return detail::decode_accum(config_.accum, raw.data(), elements_);
}

void AccumBuffer::set_scissor(std::optional<Rect> rect) { scissor_ = rect; }

Rect op_rect(const std::optional<Rect>& scissor, int width, int height) {
  int x0 = 0, y0 = 0, x1 = width, y1 = height;
  if (scissor) {
    x0 = std::max(x0, scissor->x);
    y0 = std::max(y0, scissor->y);
    x1 = std::min(x1, scissor->x + std::max(scissor->width, 0));
    y1 = std::min(y1, scissor->y + std::max(scissor->height, 0));
  }
  return {x0, y0, std::max(x1 - x0, 0), std::max(y1 - y0, 0)};
}

bool AccumBuffer::op_range(std::size_t& base, std::size_t& row, cl::NDRange& global) const {
  const Rect r = op_rect(scissor_, config_.width, config_.height);
  const int x0 = r.x, y0 = r.y, x1 = r.x + r.width, y1 = r.y + r.height;
  if (x1 <= x0 || y1 <= y0) return false;
  const std::size_t c = static_cast<std::size_t>(config_.channels);
  row = static_cast<std::size_t>(config_.width) * c;
  base = static_cast<std::size_t>(y0) * row + static_cast<std::size_t>(x0) * c;
  if (x0 == 0 && x1 == config_.width)  // whole rows: one contiguous 1-D range
    global = cl::NDRange(static_cast<std::size_t>(y1 - y0) * row, 1);
  else
    global = cl::NDRange(static_cast<std::size_t>(x1 - x0) * c, static_cast<std::size_t>(y1 - y0));
  return true;
}

cl::Event AccumBuffer::run(cl::Kernel& kernel, const cl::Buffer* colour, float value) {
  std::size_t base = 0, row = 0;
  cl::NDRange global;
  cl::Event event;
  if (!op_range(base, row, global)) return event;
  cl_uint arg = 0;
  kernel.setArg(arg++, accum_);
  if (colour) kernel.setArg(arg++, *colour);
  kernel.setArg(arg++, static_cast<cl_uint>(base));
  kernel.setArg(arg++, static_cast<cl_uint>(row));
  kernel.setArg(arg++, value);
  // Whole-row ranges get explicit work-groups of 1024 work-items, which
  // PoCL vectorises well; other rectangles let the driver choose.
  const bool rows = global.get()[1] == 1 && global.get()[0] % 1024 == 0;
  device_.queue().enqueueNDRangeKernel(kernel, cl::NullRange, global,
                                       rows ? cl::NDRange(1024, 1) : cl::NullRange, nullptr, &event);
  return event;
}

void AccumBuffer::clear(float value) { run(k_clear_, nullptr, clear_value(value)); }

void AccumBuffer::accum(float weight) {
  if (weight != 0.0f) run(k_accum_, &color_, weight);
}

cl::Event AccumBuffer::enqueue_accum(float weight) { return run(k_accum_, &color_, weight); }

void AccumBuffer::accum_from(const cl::Buffer& colour, float weight) {
  if (weight != 0.0f) run(k_accum_, &colour, weight);
}

void AccumBuffer::accum_from_unorm8(const cl::Buffer& bytes, float weight) {
  if (weight != 0.0f) run(k_accum_from_unorm8_, &bytes, weight);
}

void AccumBuffer::accum_from_many(const cl::Buffer* const* sources, const float* weights, std::size_t n,
                                  bool unorm8) {
  if (n > kManyTaps) throw std::invalid_argument("AccumBuffer::accum_from_many: more than kManyTaps sources");
  // ACCUM 0 is not run (as accum_from): those taps are left out.
  const cl::Buffer* src[kManyTaps];
  float w[kManyTaps];
  std::size_t m = 0;
  for (std::size_t k = 0; k < n; ++k)
    if (weights[k] != 0.0f) {
      src[m] = sources[k];
      w[m++] = weights[k];
    }
  if (m == 0) return;
  std::size_t base = 0, row = 0;
  cl::NDRange global;
  if (!op_range(base, row, global)) return;
  cl::Kernel& kernel = (unorm8 ? k_accum_from_many_unorm8_ : k_accum_from_many_)[m - 1];
  cl_uint arg = 0;
  kernel.setArg(arg++, accum_);
  for (std::size_t k = 0; k < kManyTaps; ++k) kernel.setArg(arg++, *src[k < m ? k : 0]);  // past m: not read
  kernel.setArg(arg++, static_cast<cl_uint>(base));
  kernel.setArg(arg++, static_cast<cl_uint>(row));
  for (std::size_t k = 0; k < kManyTaps; ++k) kernel.setArg(arg++, k < m ? w[k] : 0.0f);
  const bool rows = global.get()[1] == 1 && global.get()[0] % 1024 == 0;
  device_.queue().enqueueNDRangeKernel(kernel, cl::NullRange, global,
                                       rows ? cl::NDRange(1024, 1) : cl::NullRange);
}

void AccumBuffer::load(float weight) { run(k_load_, &color_, weight); }

void AccumBuffer::add(float value) {
  if (value != 0.0f) run(k_add_, nullptr, value);
}

void AccumBuffer::mult(float value) {
  if (value != 1.0f) run(k_mult_, nullptr, value);
}

void AccumBuffer::ret(float value) {
  run(k_return_, &color_, accum_return_scale(config_.accum, value));
}

void AccumBuffer::finish() const {
  device_.queue().finish();
}

}  // namespace accumcl
