// Shared by the libFuzzer targets of tests/fuzz/ (docs/sanitizers.md).
//
// A target feeds its input to one parser. An InputError is the parser's
// documented answer to bad input and ends the run quietly; anything else
// escaping it (std::out_of_range, std::length_error, a json exception, ...)
// is a finding, and libFuzzer reports the uncaught exception as a crash.
// FUZZ_CHECK states an invariant of an accepted input; it aborts when it
// does not hold, so that libFuzzer saves the input.
#pragma once

#include "accumcl/error.hpp"

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#define FUZZ_CHECK(cond, what)                                                          \
  do {                                                                                  \
    if (!(cond)) {                                                                      \
      std::fprintf(stderr, "FUZZ_CHECK failed at %s:%d: %s\n  %s\n", __FILE__, __LINE__, \
                   #cond, std::string(what).c_str());                                   \
      std::abort();                                                                     \
    }                                                                                   \
  } while (0)

namespace accumcl::fuzz {

inline std::string text_of(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

// Runs f(); returns true when it returned, false when it threw InputError.
template <class F>
bool accepts(F&& f) {
  try {
    f();
    return true;
  } catch (const InputError&) {
    return false;
  }
}

}  // namespace accumcl::fuzz
