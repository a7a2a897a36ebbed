// The emulated accumulation buffer (glAccum semantics) and the 3dfx T-buffer.
// Formats and arithmetic: shared/DESIGN.md, "Accumulation-buffer model", and
// docs/precision.md. Each op runs as an OpenCL kernel (kernels/accum.cl); the
// per-format arithmetic lives in kernels/accum_ops.cl so that fused kernels
// (the renderer's) share it. ReferenceAccumBuffer is the plain C++ model with
// the same arithmetic, which the tests compare against.
#pragma once

#include "accumcl/device.hpp"
#include "accumcl/image_io.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace accumcl {

enum class ColorFormat { Fp32, Unorm8 };
enum class AccumFormat { Fp32, Fp64, Fp32c, Fp16, Snorm16 };
enum class Overflow { Wrap, Saturate };

ColorFormat parse_color_format(std::string_view s);  // "fp32" | "unorm8"; InputError otherwise
AccumFormat parse_accum_format(std::string_view s);  // "fp32" | "fp64" | "fp32c" | "fp16" | "snorm16"
Overflow parse_overflow(std::string_view s);         // "wrap" | "saturate"
std::string to_string(ColorFormat f);
std::string to_string(AccumFormat f);
std::string to_string(Overflow o);

struct AccumConfig {
  int width = 0;
  int height = 0;
  int channels = 4;  // 1 to 4
  ColorFormat color = ColorFormat::Fp32;
  AccumFormat accum = AccumFormat::Fp32;
  Overflow overflow = Overflow::Wrap;  // snorm16 only
};

// The rectangle an op is limited to (glScissor); pixels outside are untouched.
struct Rect {
  int x = 0, y = 0, width = 0, height = 0;
};

// The -D options that select the format arithmetic in kernels/accum_ops.cl,
// for kernels of other modules that accumulate (the renderer's fused path).
std::string accum_build_options(const AccumConfig& config);

class AccumBuffer {
 public:
  AccumBuffer(const Device& device, const AccumConfig& config);

  const AccumConfig& config() const { return config_; }
  const Device& device() const { return device_; }

  // The device-side colour buffer: width*height*channels floats (Fp32) or
  // uchars (Unorm8), interleaved. Rasterizers write into it; ACCUM and LOAD
  // read it; RETURN writes it.
  const cl::Buffer& color_buffer() const { return color_; }
  // The device-side accumulation buffer, in the format's storage type.
  const cl::Buffer& accum_buffer() const { return accum_; }

  // Uploads an image into the colour buffer (unorm8: round to nearest).
  // The image must match width, height and channels.
  void upload_color(const Image& image);
  // The colour buffer as linear floats (unorm8 k -> k/255).
  Image download_color() const;
  // The accumulation buffer as doubles in colour units (snorm16: raw/32767).
  std::vector<double> download_accum() const;
  // Raw storage, for bit-exact tests: snorm16 as int16, fp16 as uint16 bits, ...
  std::vector<std::uint8_t> download_accum_raw() const;

  void set_scissor(std::optional<Rect> rect);

  void clear(float value);   // CLEAR v
  void accum(float weight);  // ACCUM w: acc += w * colour
  void load(float weight);   // LOAD w:  acc  = w * colour
  void add(float value);     // ADD v:   acc += v
  void mult(float value);    // MULT v:  acc *= v
  void ret(float value);     // RETURN v: colour = v * acc (clamped for unorm8)
  void finish() const;

 private:
  const Device& device_;
  AccumConfig config_;
  std::optional<Rect> scissor_;
  cl::Buffer color_;
  cl::Buffer accum_;
  cl::Program program_;
};

// The plain C++ model of the same arithmetic, on host memory.
class ReferenceAccumBuffer {
 public:
  explicit ReferenceAccumBuffer(const AccumConfig& config);
  const AccumConfig& config() const { return config_; }
  void upload_color(const Image& image);
  Image download_color() const;
  std::vector<double> download_accum() const;
  std::vector<std::uint8_t> download_accum_raw() const;
  void set_scissor(std::optional<Rect> rect);
  void clear(float value);
  void accum(float weight);
  void load(float weight);
  void add(float value);
  void mult(float value);
  void ret(float value);

 private:
  AccumConfig config_;
  std::optional<Rect> scissor_;
  std::vector<float> color_f_;
  std::vector<std::uint8_t> color_u8_;
  std::vector<std::uint8_t> accum_;  // storage of the accum format
};

}  // namespace accumcl
