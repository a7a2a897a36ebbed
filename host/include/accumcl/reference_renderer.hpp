// The plain C++ reference renderer: the scene evaluated in double precision,
// straight from the Scene (not from the kernels' records), for the tests.
#pragma once

#include "accumcl/accum_buffer.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/rasterizer.hpp"
#include "accumcl/scene.hpp"
#include "accumcl/schedule.hpp"

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

namespace accumcl {

// The scene's colour (r, g, b; grey scenes repeat it) at point (x, y) and
// absolute time `time`: objects painted in order over the background.
std::array<double, 3> reference_shade(const Scene& scene, double x, double y, double time);

// One pass: pixel (i, j) = sum_k w_k shade(i + 0.5 + dx + ox_k, j + 0.5 + dy + oy_k),
// in double. `channels` values per pixel, interleaved.
//
// Each function here takes an optional `region` of the frame (frame pixels,
// as a tile of a render in bands, accumcl/bands.hpp): the result then holds
// only its pixels, row-major from its corner, each computed at its frame
// coordinates (i, j) exactly as in the whole frame. And `rolling_shutter`,
// a readout time D (frames): frame row j is drawn at each pass's time plus
// D ((j + 1/2)/H - 1/2), H the scene's height (0: a global shutter).
std::vector<double> reference_pass(const Scene& scene, const std::vector<SpatialSample>& pattern,
                                   double time, double dx, double dy, int channels,
                                   std::optional<Rect> region = std::nullopt,
                                   double rolling_shutter = 0);

// The ideal frame: sum_i w_i pass_i, in double, with no colour quantisation
// and no accumulation format.
std::vector<double> reference_render_ideal(const Scene& scene, const Schedule& schedule,
                                           const std::vector<SpatialSample>& pattern,
                                           std::int64_t frame, int channels,
                                           std::optional<Rect> region = std::nullopt,
                                           double rolling_shutter = 0);

// The emulated frame in plain C++: each pass rounded to float and put through
// ReferenceAccumBuffer (CLEAR 0, ACCUM w_i, RETURN 1) with `config`'s formats
// (its width and height are replaced by the region's, or the scene's).
Image reference_render(const Scene& scene, const Schedule& schedule,
                       const std::vector<SpatialSample>& pattern, std::int64_t frame,
                       const AccumConfig& config, std::optional<Rect> region = std::nullopt,
                       double rolling_shutter = 0);

}  // namespace accumcl
