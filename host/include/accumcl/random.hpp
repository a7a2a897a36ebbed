// Counter-based random numbers (Random123's Philox4x32-10), keyed by
// (seed, frame, pass, dimension): the same key gives the same number in any
// order, on the host and in OpenCL kernels alike.
#pragma once

#include <array>
#include <cstdint>

namespace accumcl {

// Four 32-bit words for counter (frame, pass, dimension) under key seed:
// key = {seed low, seed high}, counter = {frame low, frame high, pass, dimension}.
std::array<std::uint32_t, 4> philox_words(std::uint64_t seed, std::int64_t frame,
                                          std::uint32_t pass, std::uint32_t dimension);

// A uniform double in [0, 1) with 53 random bits, from the first two words.
double uniform01(std::uint64_t seed, std::int64_t frame, std::uint32_t pass,
                 std::uint32_t dimension);

}  // namespace accumcl
