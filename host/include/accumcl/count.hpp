// Counts as every option and environment variable takes them: passes,
// samples, seeds, repeats, threads, channels, a compression level, the
// T-buffer's M, a device index, bytes. One reading, so that the same
// malformed input is refused everywhere, in the same words, under the name
// of what gave it (docs/reliability.md).
#pragma once

#include <cstdint>
#include <string_view>

namespace accumcl {

// `text` as a count from lo to hi: decimal digits and nothing else (leading
// zeros allowed) — no sign, space, exponent, fraction, "0x" or suffix. Else
// an InputError "NAME: expected WHAT from LO to HI (decimal digits only),
// got 'TEXT'", the text cut as echo() cuts it. `name` is the option or the
// variable ("--max-samples", "ACCUMCL_DEVICE", "--hardware tbuffer:M").
std::uint64_t parse_count(std::string_view name, std::string_view text, std::uint64_t lo, std::uint64_t hi,
                          std::string_view what = "a whole number");

}  // namespace accumcl
