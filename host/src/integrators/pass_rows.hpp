// What the kinds that draw passes share (passes_kind.cpp, auto_kind.cpp).
#pragma once

#include "accumcl/accum_buffer.hpp"
#include "accumcl/render_options.hpp"

#include <cstdint>
#include <vector>

namespace accumcl {

// The colour buffer's and the accumulation buffer's (or the T-buffer's M
// 8-bit sub-buffers') bytes per frame row.
std::vector<std::uint64_t> pass_row_bytes(const RenderOptions& o, const AccumConfig& c);

}  // namespace accumcl
