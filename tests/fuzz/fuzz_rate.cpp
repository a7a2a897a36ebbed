// libFuzzer target: resample's frame rates, parse_rate ("240", "23.976",
// "24000/1001"), and edge modes. An accepted rate is finite and > 0, and its
// to_string parses again to (nearly) the same value.
#include "fuzz_common.hpp"

#include "accumcl/resample_plan.hpp"

#include <cmath>
#include <cstdlib>

using namespace accumcl;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = fuzz::text_of(data, size);
  fuzz::accepts([&] { parse_edge_mode(text); });
  Rate r;
  if (!fuzz::accepts([&] { r = parse_rate(text); })) return 0;
  const double v = r.value();
  FUZZ_CHECK(std::isfinite(v) && v > 0, text);
  FUZZ_CHECK(std::isfinite(r.num) && r.num > 0 && std::isfinite(r.den) && r.den > 0, text);
  // The rate is the number typed (or the quotient of the two), whatever
  // exact ratio parse_rate keeps it as.
  const auto slash = text.find('/');
  const double typed = slash == std::string::npos
                           ? std::strtod(text.c_str(), nullptr)
                           : std::strtod(text.substr(0, slash).c_str(), nullptr) /
                                 std::strtod(text.substr(slash + 1).c_str(), nullptr);
  FUZZ_CHECK(std::fabs(typed - v) <= 1e-12 * v, text + " gives " + std::to_string(v));
  const std::string shown = to_string(r);
  Rate again;
  FUZZ_CHECK(fuzz::accepts([&] { again = parse_rate(shown); }), text + " -> " + shown);
  // to_string prints 10 significant digits.
  FUZZ_CHECK(std::fabs(again.value() - v) <= 1e-9 * v, text + " -> " + shown);
  return 0;
}
