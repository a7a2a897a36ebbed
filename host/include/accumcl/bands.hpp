// Tiling: a frame whose buffers exceed what the device (or, for a CPU
// device, the host) can allocate is rendered in bands of whole rows, each
// band through the same kernels with its own pixel origin, and assembled into
// one Image that equals the untiled frame bit for bit: every kernel places a
// pixel's samples at origin + global id, in frame coordinates, with the
// arithmetic of an untiled frame (kernels/raster.cl, kernels/exact.cl), and
// every accumulation op works per element. docs/reliability.md, "Bands".
// Pure arithmetic: no OpenCL here.
#pragma once

#include "accumcl/rect.hpp"

#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace accumcl {

// $ACCUMCL_MAX_ALLOC_BYTES: a per-buffer limit below the device's own
// (tests use it to force tiling on small scenes); 0 when unset or empty.
// InputError naming the variable unless it is a whole number of bytes, at
// least 1, written in decimal digits only (no sign, no suffix, at most 2^63).
std::uint64_t max_alloc_from_environment();

// What the buffers of one band may take; 0: no limit of that kind.
struct BufferLimits {
  std::uint64_t per_buffer = 0;  // each buffer (the device's largest allocation)
  std::uint64_t in_all = 0;      // all of them together
  std::uint64_t rows = 0;        // rows of a band (what the host can hold besides the frame)
};

// Rows per band for a frame `height` rows high whose buffers need
// row_bytes[i] bytes per row each: `height` when the whole frame fits,
// else the most rows that fit, a multiple of `align` when at least `align`
// rows fit (so that bands keep the frame's grid of culling tiles), and as
// even a split as that allows; 0 when not even one row fits.
int band_rows(int height, std::span<const std::uint64_t> row_bytes, const BufferLimits& limits,
              int align);

// The bands of a width x height frame in bands of `rows` rows, top to bottom;
// the last one holds what is left (fewer rows when `rows` does not divide
// `height`).
std::vector<Rect> row_bands(int width, int height, int rows);

}  // namespace accumcl
