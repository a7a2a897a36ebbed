// The emulated 3dfx T-buffer: kernels tbuffer_commit and tbuffer_scanout of
// kernels/accum.cl.
#include "accumcl/tbuffer.hpp"

#include "accumcl/count.hpp"
#include "accumcl/error.hpp"

#include <cmath>

namespace accumcl {

int parse_tbuffer_samples(std::string_view m) {
  const std::uint64_t n = parse_count("--hardware tbuffer:M", m, 2, 8);
  if (n == 2 || n == 4 || n == 8) return static_cast<int>(n);
  throw InputError("--hardware tbuffer:" + std::string(m) +
                   ": the T-buffer has 2, 4 or 8 sub-buffers (tbuffer:2, tbuffer:4, tbuffer:8)");
}

void check_tbuffer_schedule(const std::vector<double>& weights, int samples) {
  if (static_cast<int>(weights.size()) != samples)
    throw InputError("--hardware tbuffer:" + std::to_string(samples) + " draws exactly " +
                     std::to_string(samples) + " passes, the schedule has " +
                     std::to_string(weights.size()) + " (use --samples " +
                     std::to_string(samples) + " --weighting importance)");
  const double w0 = weights.empty() ? 0.0 : weights.front();
  for (double w : weights)
    if (!(w > 0) || !(std::abs(w - w0) <= 1e-12 * std::abs(w0)))
      throw InputError("--hardware tbuffer:" + std::to_string(samples) +
                       " averages its passes with equal weights, but the schedule's weights "
                       "differ or are not positive (use --weighting importance)");
}

std::vector<std::uint8_t> reference_tbuffer_scanout(const std::vector<std::uint8_t>& sub, int samples,
                                                    std::size_t n) {
  std::vector<std::uint8_t> out(n);
  const unsigned m = static_cast<unsigned>(samples);
  for (std::size_t i = 0; i < n; ++i) {
    unsigned sum = 0;
    for (unsigned k = 0; k < m; ++k) sum += sub[k * n + i];
    out[i] = static_cast<std::uint8_t>((sum + m / 2) / m);
  }
  return out;
}

TBuffer::TBuffer(const Device& device, const AccumConfig& config, int samples)
    : device_(device), config_(config), samples_(samples) {
  if (samples != 2 && samples != 4 && samples != 8)
    throw InputError("T-buffer: " + std::to_string(samples) + " sub-buffers (expected 2, 4 or 8)");
  if (config.width <= 0 || config.height <= 0 || config.channels < 1 || config.channels > 4)
    throw InputError("T-buffer: bad size or channel count");
  elements_ = static_cast<std::size_t>(config.width) * config.height * config.channels;
  const std::size_t cbytes = config.color == ColorFormat::Fp32 ? 4 : 1;
  AccumConfig opts = config;
  opts.accum = AccumFormat::Fp32;
  opts.overflow = Overflow::Wrap;
  color_ = cl::Buffer(device_.context(), CL_MEM_READ_WRITE, elements_ * cbytes);
  sub_ = cl::Buffer(device_.context(), CL_MEM_READ_WRITE, elements_ * samples);
  program_ = device_.program({"accum_ops.cl", "accum.cl"}, accum_build_options(opts));
  k_commit_ = cl::Kernel(program_, "tbuffer_commit");
  k_scanout_ = cl::Kernel(program_, "tbuffer_scanout");
  const cl_uchar zero = 0;
  device_.queue().enqueueFillBuffer(color_, zero, 0, elements_ * cbytes);
  device_.queue().enqueueFillBuffer(sub_, zero, 0, elements_ * samples);
}

void TBuffer::upload_color(const Image& image) {
  if (image.width != config_.width || image.height != config_.height ||
      image.channels != config_.channels)
    throw InputError("colour image does not match the T-buffer's size");
  write_color_buffer(device_.queue(), color_, config_.color, image);
}

Image TBuffer::download_color() const {
  Image out(config_.width, config_.height, config_.channels);
  read_color_buffer(device_.queue(), color_, config_.color, out);
  return out;
}

void TBuffer::commit(int index) {
  if (index < 0 || index >= samples_)
    throw InputError("T-buffer: sub-buffer " + std::to_string(index) + " of " +
                     std::to_string(samples_));
  k_commit_.setArg(0, color_);
  k_commit_.setArg(1, sub_);
  k_commit_.setArg(2, static_cast<cl_uint>(index));
  k_commit_.setArg(3, static_cast<cl_uint>(elements_));
  device_.queue().enqueueNDRangeKernel(k_commit_, cl::NullRange, cl::NDRange(elements_));
}

void TBuffer::scanout() {
  k_scanout_.setArg(0, sub_);
  k_scanout_.setArg(1, static_cast<cl_uint>(samples_));
  k_scanout_.setArg(2, static_cast<cl_uint>(elements_));
  k_scanout_.setArg(3, color_);
  device_.queue().enqueueNDRangeKernel(k_scanout_, cl::NullRange, cl::NDRange(elements_));
}

std::vector<std::uint8_t> TBuffer::download_sub_buffers() const {
  std::vector<std::uint8_t> out(elements_ * samples_);
  device_.queue().enqueueReadBuffer(sub_, CL_TRUE, 0, out.size(), out.data());
  return out;
}

void TBuffer::finish() const {
  device_.queue().finish();
}

}  // namespace accumcl
