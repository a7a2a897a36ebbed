// The emulated accumulation buffer (glAccum semantics; the 3dfx T-buffer is
// tbuffer.hpp). Formats and arithmetic: docs/accum.md; their error against
// the number of passes: docs/precision.md. Each op runs as an OpenCL kernel
// (kernels/accum.cl); the per-format arithmetic lives in kernels/accum_ops.cl
// so that fused kernels (the renderer's) share it. ReferenceAccumBuffer is the plain C++ model with
// the same arithmetic, which the tests compare against.
#pragma once

#include "accumcl/accum_target.hpp"
#include "accumcl/device.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/rect.hpp"

#include <cstddef>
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

// An op's scissor (glScissor) is a Rect (accumcl/rect.hpp); pixels outside
// it are untouched.

// The part of a width x height buffer an op touches: the whole buffer, or the
// scissor rectangle clipped to it (possibly empty: width or height 0).
Rect op_rect(const std::optional<Rect>& scissor, int width, int height);

// The -D options that select the format arithmetic in kernels/accum_ops.cl,
// for kernels of other modules that accumulate (the renderer's fused path).
std::string accum_build_options(const AccumConfig& config);

// Bytes of accumulation storage per colour element (fp32c keeps a (hi, lo) pair).
std::size_t accum_bytes_per_element(AccumFormat format);

// Sums of passes split over several buffers (`render --split passes`,
// docs/cluster.md). check_accum_split throws InputError when partial sums of
// `config`'s format cannot be added up to the single buffer's: snorm16 with
// --overflow saturate (a clamped partial sum loses what the others would
// have brought back), fp16 and fp32c (their partial sums carry rounding
// state that one addition does not reproduce). add_accum_raw adds raw
// storage `part` (download_accum_raw's layout) into `sum`, element by
// element, in the format's own addition: snorm16 modulo 2^16, so partial
// sums give the single buffer's bits for any split; fp32 and fp64 one
// rounded addition, so the result depends on the split (docs/cluster.md
// gives the bound).
void check_accum_split(const AccumConfig& config);
void add_accum_raw(const AccumConfig& config, std::vector<std::uint8_t>& sum,
                   const std::vector<std::uint8_t>& part);

// The `scale` argument of acc_return / acc_return_value in accum_ops.cl for
// RETURN v: v/32767 for snorm16 (as Mesa computes it, in float), v otherwise.
float accum_return_scale(AccumFormat format, float value);

// The colour-buffer conversions shared by kernels and references.
// unorm8_from_float: Mesa's float_to_ubyte (0 for v <= 0 or NaN, 255 for
// v >= 1, else v*(255/256) + 32768 in float, whose low mantissa byte is
// round(v*255)). unorm8_to_float: k * (1.0f/255.0f), as Mesa unpacks RGBA8.
std::uint8_t unorm8_from_float(float v);
float unorm8_to_float(std::uint8_t k);

// Copies an image into a device colour buffer of `format` (unorm8: quantised
// with unorm8_from_float) and back; shared by AccumBuffer and TBuffer. The
// image must hold exactly the buffer's element count.
void write_color_buffer(const cl::CommandQueue& queue, const cl::Buffer& buffer, ColorFormat format,
                        const Image& image);
void read_color_buffer(const cl::CommandQueue& queue, const cl::Buffer& buffer, ColorFormat format,
                       Image& image);

// IEEE binary16, round to nearest even (overflow to infinity, subnormals kept,
// every NaN to the quiet NaN 0x7e00 with the sign kept).
std::uint16_t float_to_half(float v);
float half_to_float(std::uint16_t h);

class AccumBuffer final : public AccumTarget {
 public:
  AccumBuffer(const Device& device, const AccumConfig& config);

  // As an AccumTarget: any weights; CLEAR 0, ACCUM w per pass, RETURN 1.
  void check_weights(const std::vector<double>&) const override {}
  void begin_frame() override { clear(0.0f); }
  void add_pass(int, float weight) override { accum(weight); }
  void end_frame() override { ret(1.0f); }
  FusedBinding fused_binding() const override;

  const AccumConfig& config() const { return config_; }
  const Device& device() const { return device_; }

  // The device-side colour buffer: width*height*channels floats (Fp32) or
  // uchars (Unorm8), interleaved. Rasterizers write into it; ACCUM and LOAD
  // read it; RETURN writes it.
  const cl::Buffer& color_buffer() const override { return color_; }
  // The device-side accumulation buffer, in the format's storage type.
  const cl::Buffer& accum_buffer() const { return accum_; }

  // Uploads an image into the colour buffer (unorm8: round to nearest).
  // The image must match width, height and channels.
  void upload_color(const Image& image);
  // The colour buffer as linear floats (unorm8 k -> k/255).
  Image download_color() const override;
  // The accumulation buffer as doubles in colour units (snorm16: raw/32767).
  std::vector<double> download_accum() const;
  // Raw storage, for bit-exact tests: snorm16 as int16, fp16 as uint16 bits, ...
  std::vector<std::uint8_t> download_accum_raw() const;
  // Replaces the storage with `raw` (download_accum_raw's layout and size).
  void upload_accum_raw(const std::vector<std::uint8_t>& raw);

  void set_scissor(std::optional<Rect> rect);

  // The ops, as glAccum (docs/accum.md gives each format's arithmetic).
  // CLEAR clamps v to [-1, 1] as glClearAccum does; as in Mesa, ACCUM 0,
  // ADD 0 and MULT 1 are not run. Ops are enqueued; finish() waits.
  void clear(float value);   // CLEAR v
  void accum(float weight);  // ACCUM w: acc += w * colour
  void load(float weight);   // LOAD w:  acc  = w * colour
  void add(float value);     // ADD v:   acc += v
  void mult(float value);    // MULT v:  acc *= v
  void ret(float value);     // RETURN v: colour = v * acc (clamped for unorm8)
  void finish() const;

  // Enqueues ACCUM w and returns its event (for profiling, e.g. benchmarks).
  cl::Event enqueue_accum(float weight);

  // ACCUM w with the colour read from `colour` instead of the colour buffer:
  // a buffer of the colour buffer's format and layout (width*height*channels
  // floats, or uchars for Unorm8). The same arithmetic, scissor and skip of
  // ACCUM 0 as accum(); the colour buffer is left as it is. Lets one decoded
  // frame on the device feed several accumulation buffers without uploads.
  void accum_from(const cl::Buffer& colour, float weight);
  // ACCUM w from 8-bit values k (width*height*channels uchars), each read as
  // unorm8_to_float(k) = k/255 whatever the colour format: bit for bit
  // upload_color(an image of k/255) + accum(w) for an Fp32 colour buffer.
  void accum_from_unorm8(const cl::Buffer& bytes, float weight);
  // The most taps accum_from_many takes in one call.
  static constexpr std::size_t kManyTaps = 8;
  // ACCUM weights[k] from sources[k] for k = 0 .. n-1 in that order, n <=
  // kManyTaps, in one kernel launch: the storage is bit for bit what n calls
  // accum_from(*sources[k], weights[k]) give (accum_from_unorm8 with
  // `unorm8`), ACCUM 0 skipped as there; each element of the storage is read
  // and written once instead of n times.
  void accum_from_many(const cl::Buffer* const* sources, const float* weights, std::size_t n, bool unorm8);

 private:
  // The rectangle ops cover (scissor clipped to the buffer), as
  // (base index, row length, global size); false when it is empty.
  bool op_range(std::size_t& base, std::size_t& row, cl::NDRange& global) const;
  // Enqueues kernel(acc, [colour,] base, row, value) over op_range(); the
  // colour argument is left out when `colour` is null.
  cl::Event run(cl::Kernel& kernel, const cl::Buffer* colour, float value);

  Device device_;  // a shared handle
  AccumConfig config_;
  std::optional<Rect> scissor_;
  std::size_t elements_ = 0;  // width * height * channels
  cl::Buffer color_;
  cl::Buffer accum_;
  cl::Program program_;
  cl::Kernel k_clear_, k_accum_, k_load_, k_add_, k_mult_, k_return_;
  cl::Kernel k_accum_from_unorm8_;
  // accum_accum_from_many_N and ..._unorm8_N of kernels/accum.cl, N = index + 1.
  cl::Kernel k_accum_from_many_[kManyTaps], k_accum_from_many_unorm8_[kManyTaps];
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
  template <class Op>
  void for_each_in_rect(Op op);
  float color_at(std::size_t i) const;

  AccumConfig config_;
  std::optional<Rect> scissor_;
  std::vector<float> color_f_;
  std::vector<std::uint8_t> color_u8_;
  // Storage of the accum format (only the vector of the chosen format is used).
  std::vector<float> acc_f32_;   // fp32; fp32c as interleaved (hi, lo)
  std::vector<double> acc_f64_;
  std::vector<std::uint16_t> acc_f16_;
  std::vector<std::int16_t> acc_s16_;
};

}  // namespace accumcl
