// What a frame is accumulated into: the emulated hardware's side of the
// multi-pass and fused paths. AccumBuffer (glAccum) and TBuffer (3dfx) both
// implement it, so the integrator that drives passes has no branch per kind.
#pragma once

#include "accumcl/image_io.hpp"

#include <CL/opencl.hpp>

#include <vector>

namespace accumcl {

// The fused kernel a target takes, and its trailing arguments.
struct FusedBinding {
  enum class Kernel { Accum, TBuffer } kernel = Kernel::Accum;
  const cl::Buffer* accum = nullptr;  // Accum only
  const cl::Buffer* color = nullptr;
  float return_scale = 1.0f;          // Accum only: accum_return_scale(format, 1)
};

class AccumTarget {
 public:
  virtual ~AccumTarget() = default;

  // Throws InputError when the hardware cannot take these pass weights (the
  // T-buffer's M equal weights); accumulation buffers take any.
  virtual void check_weights(const std::vector<double>& weights) const = 0;
  // Multi-pass: begin_frame(), then per pass i draw into color_buffer() and
  // add_pass(i, w_i), then end_frame(); the frame is then in the colour buffer.
  virtual void begin_frame() = 0;
  virtual const cl::Buffer& color_buffer() const = 0;
  virtual void add_pass(int index, float weight) = 0;
  virtual void end_frame() = 0;
  // Fused: the kernel that does begin, every pass and end in one launch.
  virtual FusedBinding fused_binding() const = 0;
  virtual Image download_color() const = 0;
};

}  // namespace accumcl
