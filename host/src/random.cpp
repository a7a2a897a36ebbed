// Philox4x32-10 from Random123, keyed as random.hpp states. The same
// function compiled in OpenCL C (#include <Random123/philox.h>) gives the same
// words, so a kernel can draw exactly the numbers the host draws.
#include "accumcl/random.hpp"

#include <Random123/philox.h>

namespace accumcl {

std::array<std::uint32_t, 4> philox_words(std::uint64_t seed, std::int64_t frame,
                                          std::uint32_t pass, std::uint32_t dimension) {
  const auto f = static_cast<std::uint64_t>(frame);  // two's complement for negative frames
  r123::Philox4x32 rng;
  const r123::Philox4x32::key_type key = {
      {static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)}};
  const r123::Philox4x32::ctr_type ctr = {
      {static_cast<std::uint32_t>(f), static_cast<std::uint32_t>(f >> 32), pass, dimension}};
  const r123::Philox4x32::ctr_type out = rng(ctr, key);
  return {out[0], out[1], out[2], out[3]};
}

double uniform01(std::uint64_t seed, std::int64_t frame, std::uint32_t pass,
                 std::uint32_t dimension) {
  const std::array<std::uint32_t, 4> w = philox_words(seed, frame, pass, dimension);
  // The top 53 bits of (w1 << 32 | w0), scaled by 2^-53: exactly representable, < 1.
  const std::uint64_t bits = (static_cast<std::uint64_t>(w[1]) << 32) | w[0];
  return static_cast<double>(bits >> 11) * 0x1.0p-53;
}

}  // namespace accumcl
