#include "accumcl/bands.hpp"

#include "accumcl/error.hpp"

#include <algorithm>
#include <cstdlib>
#include <limits>

namespace accumcl {

std::uint64_t max_alloc_from_environment() {
  const char* env = std::getenv("ACCUMCL_MAX_ALLOC_BYTES");
  if (!env || !*env) return 0;
  const std::string s(env);
  // Digits only: strtoull would take a sign, spaces and "0x" without a word.
  const bool digits = s.size() <= 19 && std::all_of(s.begin(), s.end(), [](unsigned char c) {
    return c >= '0' && c <= '9';
  });
  const std::uint64_t v = digits ? std::strtoull(s.c_str(), nullptr, 10) : 0;
  if (!digits || v == 0 || v > (std::uint64_t(1) << 63))
    throw InputError("ACCUMCL_MAX_ALLOC_BYTES: expected a whole number of bytes from 1 to 2^63 "
                     "(decimal digits, no suffix), got '" + echo(s) + "'");
  return v;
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
