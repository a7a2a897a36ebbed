// A rectangle of pixels: an op's scissor (accum_buffer.hpp), the part of a
// frame a tile covers (bands.hpp). x, y are its top-left pixel in the
// frame's (or buffer's) coordinates. Plain data, no OpenCL.
#pragma once

namespace accumcl {

struct Rect {
  int x = 0, y = 0, width = 0, height = 0;
};

}  // namespace accumcl
