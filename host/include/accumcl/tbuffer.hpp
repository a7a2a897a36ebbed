// The 3dfx T-buffer (--hardware tbuffer:M): M sub-buffers of 8-bit colour, one
// pass drawn into each, combined at scan-out by an equal-weight average.
// Rounding: each pass is quantised to 8 bits (round to nearest, Mesa's
// float_to_ubyte), and scan-out computes (sum + M/2) / M in integers, i.e.
// the nearest 8-bit value with halves rounded up. docs/accum.md.
#pragma once

#include "accumcl/accum_buffer.hpp"
#include "accumcl/device.hpp"
#include "accumcl/image_io.hpp"

#include <cstdint>
#include <vector>

namespace accumcl {

// Parses the argument of --hardware tbuffer:M; M must be 2, 4 or 8.
int parse_tbuffer_samples(std::string_view m);

// Throws InputError unless `weights` holds exactly M equal positive weights
// (equal to 1e-12 relative); the message points to --weighting importance.
void check_tbuffer_schedule(const std::vector<double>& weights, int samples);

// Plain C++ model of the scan-out: sub[k*n + i] for k < M.
std::vector<std::uint8_t> reference_tbuffer_scanout(const std::vector<std::uint8_t>& sub, int samples,
                                                    std::size_t n);

class TBuffer final : public AccumTarget {
 public:
  // config.color is the colour buffer the passes are drawn into and the
  // scan-out is written to; config.accum and config.overflow are unused.
  TBuffer(const Device& device, const AccumConfig& config, int samples);

  // As an AccumTarget: exactly M equal positive weights (check_tbuffer_schedule);
  // pass i is committed to sub-buffer i, the frame is the scan-out.
  void check_weights(const std::vector<double>& weights) const override {
    check_tbuffer_schedule(weights, samples_);
  }
  void begin_frame() override {}
  void add_pass(int index, float) override { commit(index); }
  void end_frame() override { scanout(); }
  FusedBinding fused_binding() const override {
    return {FusedBinding::Kernel::TBuffer, nullptr, &color_, 1.0f};
  }

  const AccumConfig& config() const { return config_; }
  int samples() const { return samples_; }

  // The colour buffer, as in AccumBuffer: a pass is drawn here, then committed.
  const cl::Buffer& color_buffer() const override { return color_; }
  void upload_color(const Image& image);
  Image download_color() const override;

  // Quantises the colour buffer into sub-buffer `index` (0 <= index < M).
  void commit(int index);
  // Writes the average of the M sub-buffers into the colour buffer.
  void scanout();
  // The sub-buffers, M*width*height*channels bytes, for tests.
  std::vector<std::uint8_t> download_sub_buffers() const;
  void finish() const;

 private:
  Device device_;
  AccumConfig config_;
  int samples_ = 0;
  std::size_t elements_ = 0;
  cl::Buffer color_;
  cl::Buffer sub_;
  cl::Program program_;
  cl::Kernel k_commit_, k_scanout_;
};

}  // namespace accumcl
