#include "accumcl/bands.hpp"

#include "accumcl/count.hpp"
#include "accumcl/error.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>

namespace accumcl {

std::uint64_t max_alloc_from_environment() {
  const char* env = std::getenv("ACCUMCL_MAX_ALLOC_BYTES");
  if (!env || !*env) return 0;
  return parse_count("ACCUMCL_MAX_ALLOC_BYTES", env, 1, std::uint64_t(1) << 63, "a whole number of bytes");
}

int band_rows(int height, std::span<const std::uint64_t> row_bytes, const BufferLimits& limits,
              int align) {
  std::uint64_t fit = static_cast<std::uint64_t>(std::max(height, 0));
  std::uint64_t sum = 0;
  for (std::uint64_t b : row_bytes) {
    if (b == 0) continue;
    sum += b;
    if (limits.per_buffer) fit = std::min(fit, limits.per_buffer / b);
  }
  if (limits.in_all && sum) fit = std::min(fit, limits.in_all / sum);
  if (limits.rows) fit = std::min(fit, limits.rows);
  const int most = static_cast<int>(fit);
  if (most >= height || most == 0) return most;
  // As few bands as `most` allows, the rows shared out evenly among them ...
  const int bands = (height + most - 1) / most;
  int rows = (height + bands - 1) / bands;
  // ... on the culling grid where the grid fits: the even split rounded up
  // to it, else the most whole grid rows.
  if (align > 1 && most >= align) {
    const int up = (rows + align - 1) / align * align;
    rows = up <= most ? up : most / align * align;
  }
  return rows;
}

std::vector<Rect> row_bands(int width, int height, int rows) {
  std::vector<Rect> out;
  if (rows <= 0) return out;
  for (int y = 0; y < height; y += rows) out.push_back({0, y, width, std::min(rows, height - y)});
  return out;
}

}  // namespace accumcl
