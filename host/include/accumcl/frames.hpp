// Frame numbers and ranges: the bounds on them and --frames' A-B
// (docs/reliability.md, "Time at large frame numbers").
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace accumcl {

// Bounds on frames (docs/reliability.md). A frame number is at most 2^36 in
// magnitude: the pass paths compute a pass's time k + t in double, which
// holds t to 2^-17 frames there; measured, their renders at frames up to
// 2^37 equal those at frame 0 of the same motion bit for bit, and differ
// from 2^38 on (exact integration counts time from the frame and is right
// at any frame). One command renders, reads or writes at most
// kMaxFramesPerCommand frames: 10^6 is over 11 hours at 24 fps, and a range
// past it is far more often a typo than a job (split a real one in parts).
inline constexpr int kMaxFrameNumberLog2 = 36;
inline constexpr std::int64_t kMaxFrameNumber = std::int64_t{1} << kMaxFrameNumberLog2;
// "2^36 = 68719476736", for messages.
inline std::string max_frame_number_text() {
  return "2^" + std::to_string(kMaxFrameNumberLog2) + " = " + std::to_string(kMaxFrameNumber);
}
inline constexpr std::int64_t kMaxFramesPerCommand = 1'000'000;
// A shutter offset (render's and resample's --shutter-offset) is at most
// this many frames either way: the filter's centre stays among frame numbers
// a command can name.
inline constexpr double kMaxShutterOffset = 1e6;

// An inclusive range of frame numbers, as --frames, --in-frames and
// --out-frames take them.
struct FrameRange {
  std::int64_t first = 0;
  std::int64_t last = -1;  // inclusive; last < first is empty
  // Saturates at INT64_MAX (the range -2^63..2^63-1 holds 2^64 frames).
  std::int64_t size() const {
    if (last < first) return 0;
    const std::uint64_t d = static_cast<std::uint64_t>(last) - static_cast<std::uint64_t>(first);
    return d >= static_cast<std::uint64_t>(INT64_MAX) ? INT64_MAX : static_cast<std::int64_t>(d + 1);
  }
  bool contains(std::int64_t f) const { return f >= first && f <= last; }
};
// "A-B" (A <= B, integers, either may be negative: "-5--1") or "A"; each
// number at most kMaxFrameNumber in magnitude.
FrameRange parse_frame_range(std::string_view text);
std::string to_string(const FrameRange& r);  // "A-B"
// Throws InputError("<what> A-B: N frames, more than ...") when `r`
// holds more than kMaxFramesPerCommand frames.
void check_frame_count(const FrameRange& r, const std::string& what);

}  // namespace accumcl
