// Sobol' points from the Joe–Kuo direction numbers (new-joe-kuo-6.21201, the
// first kSobolDimensions dimensions), unscrambled or scrambled by Owen's
// nested uniform scramble (hash-based, as pbrt-v4 does it) or by a random
// digital shift. Points are in natural order: point i is the XOR of the
// direction numbers of the set bits of i (not Gray-code order), so the first
// 2^k points form a (0, k, 2)-net in dimensions 0 and 1, and scrambling keeps it.
// Pure maths; see docs/schedules.md.
#pragma once

#include <cstdint>

namespace accumcl {

// Dimensions with embedded direction numbers (0 = van der Corput).
inline constexpr int kSobolDimensions = 9;

// The unscrambled coordinate as a 32-bit binary fraction: u = bits * 2^-32.
// Throws std::out_of_range for dimension outside [0, kSobolDimensions).
std::uint32_t sobol_bits(std::uint32_t index, int dimension);

// Owen's nested uniform scramble of a 32-bit fraction: digit b (from the top)
// is flipped by a hash of (seed, b, the digits above b). A bijection that maps
// every elementary interval [k 2^-m, (k+1) 2^-m) onto another one.
std::uint32_t owen_scramble(std::uint32_t bits, std::uint64_t seed);

// Owen-scrambled coordinate in [0, 1) with 53 bits: the 32 scrambled digits,
// then 21 further digits drawn by the same nested hash (the unscrambled point
// has zeros there, so this is what scrambling every digit would give).
double sobol_owen(std::uint32_t index, int dimension, std::uint64_t seed);

// Random digital shift: (bits << 21) XOR the low 53 bits of `shift`, times 2^-53.
double sobol_shift(std::uint32_t index, int dimension, std::uint64_t shift);

}  // namespace accumcl
