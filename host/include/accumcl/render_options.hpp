// What a render is asked for: the temporal filter and schedule, the
// spatial pattern, the buffer formats and hardware, the integrator kind and
// the options every path shares (Renderer, accumcl/renderer.hpp; each kind's
// check() reads them, accumcl/integrator_kind.hpp).
#pragma once

#include "accumcl/accum_buffer.hpp"
#include "accumcl/adaptive.hpp"
#include "accumcl/filter.hpp"
#include "accumcl/schedule.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

namespace accumcl {

// --hardware accum | tbuffer:M (M = 2, 4 or 8).
struct Hardware {
  enum class Kind { Accum, TBuffer } kind = Kind::Accum;
  int buffers = 0;  // M, for the T-buffer
};
Hardware parse_hardware(std::string_view s);  // InputError naming the word
std::string to_string(const Hardware& h);

// --integrate NAME: the word of a kind in the registry
// (accumcl/integrator_kind.hpp); Passes and Exact are the built-in ones.
struct Integrate {
  std::string name = "passes";
  static const Integrate Passes, Exact;
  bool operator==(const Integrate&) const = default;
};
inline const Integrate Integrate::Passes{"passes"};
inline const Integrate Integrate::Exact{"exact"};
Integrate parse_integrate(std::string_view s);  // a registered word; InputError listing them otherwise
std::string to_string(const Integrate& i);

inline constexpr int kDefaultSpatialSamples = 16;

struct RenderOptions {
  std::shared_ptr<const Filter> filter;   // temporal; null: the comb
  // The schedule's options; its `spatial` is the spatial filter of every
  // path (the per-pixel pattern, and --joint's offsets), null for
  // kDefaultSpatialFilter.
  ScheduleOptions schedule;
  int spatial_samples = kDefaultSpatialSamples;  // per pixel; 1 with --joint
  // Colour and accumulation formats; width and height come from the scene,
  // channels = 0 means the scene's (1 for grey scenes, else 3).
  AccumConfig accum{0, 0, 0};
  Hardware hardware;
  bool fused = false;
  // Tile culling and still tiles (accumcl/tile_bounds.hpp): the same frames,
  // less work; false is --full, every pixel and object in every pass.
  bool cull = true;
  // passes: the emulated hardware (the schedule, the formats); exact: the
  // N = infinity limit (accumcl/exact.hpp), which ignores both; or any
  // other registered kind.
  Integrate integrate = Integrate::Passes;
  // Each device buffer's size at most (0: the device's largest allocation);
  // $ACCUMCL_MAX_ALLOC_BYTES lowers it too, the lower of the two counts. A
  // frame whose buffers do not fit is rendered in bands of rows
  // (accumcl/bands.hpp), the same frame bit for bit.
  std::uint64_t max_alloc_bytes = 0;
  // A rolling shutter's readout time D in frames (--rolling-shutter): row y
  // is exposed D ((y + 1/2)/height - 1/2) frames after the frame's time.
  // Finite, |D| <= kMaxRollingShutter, on every path (the pass, fused and
  // T-buffer kernels draw each row at its own time, exact integration shifts
  // each row's window). 0: a global shutter, the same frames as without it.
  double rolling_shutter = 0;
  // --samples auto[:TOL] (accumcl/adaptive.hpp): passes per tile until the
  // tolerance; a speed mode, not the hardware. Needs accum {fp32 colour,
  // fp64 accumulation}, Sobol' points, the pass path, culling, no fused
  // kernel and no T-buffer (its kind refuses the others); schedule.samples
  // is then set to max_samples.
  std::optional<AutoSamples> auto_samples;
};

// The largest readout time --rolling-shutter takes, in frames.
inline constexpr double kMaxRollingShutter = 1e3;

}  // namespace accumcl
