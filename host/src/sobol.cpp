// Sobol' generator matrices built from the Joe–Kuo initial direction numbers.
#include "accumcl/sobol.hpp"

#include <array>
#include <stdexcept>
#include <string>

namespace accumcl {
namespace {

// new-joe-kuo-6.21201, the lines for dimensions 2..9 (file numbering; our
// dimension d is the file's d + 1). Dimension 1 (ours 0) has every m_k = 1.
struct JoeKuo {
  unsigned s;          // degree of the primitive polynomial
  unsigned a;          // its inner coefficients a_1 .. a_{s-1}, a_1 the top bit
  unsigned m[5];       // initial direction numbers m_1 .. m_s
};
constexpr JoeKuo kJoeKuo[kSobolDimensions - 1] = {
    {1, 0, {1}},             {2, 1, {1, 3}},          {3, 1, {1, 3, 1}},
    {3, 2, {1, 1, 1}},       {4, 1, {1, 1, 3, 3}},    {4, 4, {1, 3, 5, 13}},
    {5, 2, {1, 1, 5, 5, 17}}, {5, 4, {1, 1, 5, 5, 5}},
};

using Matrix = std::array<std::uint32_t, 32>;  // v_1 .. v_32, v_k = m_k << (32 - k)

constexpr std::array<Matrix, kSobolDimensions> make_matrices() {
  std::array<Matrix, kSobolDimensions> out{};
  for (int k = 0; k < 32; ++k) out[0][k] = 1u << (31 - k);
  for (int d = 1; d < kSobolDimensions; ++d) {
    const JoeKuo& jk = kJoeKuo[d - 1];
    std::array<std::uint64_t, 33> m{};  // m[1..32]
    for (unsigned k = 1; k <= 32; ++k) {
      if (k <= jk.s) {
        m[k] = jk.m[k - 1];
      } else {
        // m_k = 2^s m_{k-s} xor m_{k-s} xor sum_{j=1}^{s-1} 2^j a_j m_{k-j}
        std::uint64_t v = (m[k - jk.s] << jk.s) ^ m[k - jk.s];
        for (unsigned j = 1; j < jk.s; ++j)
          if ((jk.a >> (jk.s - 1 - j)) & 1u) v ^= m[k - j] << j;
        m[k] = v;
      }
      out[d][k - 1] = static_cast<std::uint32_t>(m[k] << (32 - k));
    }
  }
  return out;
}

constexpr std::array<Matrix, kSobolDimensions> kMatrices = make_matrices();

// splitmix64's finaliser: a bijective 64-bit mix.
constexpr std::uint64_t mix64(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// A hash of (seed, node) for a node of the binary tree of digit prefixes,
// numbered heap-style: the prefix's digits below a leading 1 (1 is the root).
inline std::uint64_t node_hash(std::uint64_t seed, std::uint64_t node) {
  return mix64(seed ^ (node * 0x9e3779b97f4a7c15ull));
}

}  // namespace

std::uint32_t sobol_bits(std::uint32_t index, int dimension) {
  if (dimension < 0 || dimension >= kSobolDimensions)
    throw std::out_of_range("sobol_bits: dimension " + std::to_string(dimension));
  const Matrix& v = kMatrices[static_cast<std::size_t>(dimension)];
  std::uint32_t x = 0;
  for (int k = 0; index != 0; ++k, index >>= 1)
    if (index & 1u) x ^= v[k];
  return x;
}

std::uint32_t owen_scramble(std::uint32_t bits, std::uint64_t seed) {
  // Digit `level` (0 = the top one) is flipped by a fair bit of the node
  // holding the unscrambled digits above it: points that share a prefix share
  // its flips, which is Owen's nested scramble (keying by the original rather
  // than the scrambled prefix is the same, as the map is a bijection on prefixes).
  std::uint32_t flips = 0;
  for (unsigned level = 0; level < 32; ++level) {
    const std::uint64_t node = (std::uint64_t{1} << level) | (level == 0 ? 0 : bits >> (32 - level));
    flips |= static_cast<std::uint32_t>(node_hash(seed, node) >> 63) << (31 - level);
  }
  return bits ^ flips;
}

double sobol_owen(std::uint32_t index, int dimension, std::uint64_t seed) {
  const std::uint32_t bits = sobol_bits(index, dimension);
  const std::uint64_t high = owen_scramble(bits, seed);
  // Digits 33..53: the unscrambled ones are zero, so each is a fair bit keyed by
  // the 32 digits above it and the zeros between; one hash per point suffices
  // because the whole tail below a 32-digit prefix is a single subtree.
  const std::uint64_t tail = node_hash(seed, (std::uint64_t{1} << 32) | bits) >> 43;
  return static_cast<double>((high << 21) | tail) * 0x1.0p-53;
}

double sobol_shift(std::uint32_t index, int dimension, std::uint64_t shift) {
  const std::uint64_t bits = sobol_bits(index, dimension);
  return static_cast<double>(((bits << 21) ^ shift) & ((1ull << 53) - 1)) * 0x1.0p-53;
}

}  // namespace accumcl
