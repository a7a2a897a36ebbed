#include "accumcl/count.hpp"

#include "accumcl/error.hpp"

#include <string>

namespace accumcl {

std::uint64_t parse_count(std::string_view name, std::string_view text, std::uint64_t lo, std::uint64_t hi,
                          std::string_view what) {
  std::uint64_t v = 0;
  bool ok = !text.empty();
  for (const char c : text) {
    if (c < '0' || c > '9') {
      ok = false;
      break;
    }
    const auto d = static_cast<std::uint64_t>(c - '0');
    if (v > (UINT64_MAX - d) / 10) {  // past 2^64 - 1: beyond every range
      ok = false;
      break;
    }
    v = v * 10 + d;
  }
  if (!ok || v < lo || v > hi)
    throw InputError(std::string(name) + ": expected " + std::string(what) + " from " + std::to_string(lo) +
                     " to " + std::to_string(hi) + " (decimal digits only), got '" + echo(std::string(text)) + "'");
  return v;
}

}  // namespace accumcl
