// FNV-1a, 64 bits: the project's one checksum, for the program cache's keys
// and binaries (device.cpp), the study's cache keys and row checks (study/)
// and the MPI ranks' agreement on their command (host/cli/mpi_session.cpp).
// Not cryptographic: it tells an edit or a cut from the original.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace accumcl::hash {

inline std::uint64_t fnv1a(std::string_view bytes, std::uint64_t h = 14695981039346656037ull) {
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

// Its 16 lower-case hex digits.
inline std::string hex16(std::uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

inline std::string fnv1a_hex(std::string_view text) { return hex16(fnv1a(text)); }

}  // namespace accumcl::hash
