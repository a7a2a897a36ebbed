#include "accumcl/frames.hpp"

#include "accumcl/error.hpp"

#include <cerrno>
#include <cstdint>
#include <cstdlib>

namespace accumcl {

FrameRange parse_frame_range(std::string_view text) {
  // The separator is the first '-' that is not a leading sign.
  const std::size_t sep = text.size() > 1 ? text.find('-', 1) : std::string_view::npos;
  const auto parse_int = [](std::string_view t, std::int64_t& out) {
    const std::string s(t);
    if (s.empty()) return false;
    char* end = nullptr;
    errno = 0;
    const long long v = std::strtoll(s.c_str(), &end, 10);
    if (end != s.c_str() + s.size()) return false;
    out = v;  // beyond int64 (ERANGE): LLONG_MIN or LLONG_MAX, refused as too large below
    return true;
  };
  FrameRange r;
  bool ok;
  if (sep == std::string_view::npos) {
    ok = parse_int(text, r.first);
    r.last = r.first;
  } else {
    ok = parse_int(text.substr(0, sep), r.first) && parse_int(text.substr(sep + 1), r.last);
  }
  if (!ok || r.last < r.first)
    throw InputError("bad frame range '" + echo(std::string(text)) + "': expected A-B with A <= B");
  if (r.first < -kMaxFrameNumber || r.last > kMaxFrameNumber)
    throw InputError("bad frame range '" + echo(std::string(text)) +
                     "': frame numbers are at most " + max_frame_number_text() +
                     " in magnitude");
  return r;
}

void check_frame_count(const FrameRange& r, const std::string& what) {
  if (r.size() <= kMaxFramesPerCommand) return;
  throw InputError(what + " " + to_string(r) + ": " +
                   (r.size() == INT64_MAX ? std::string("2^64") : std::to_string(r.size())) +
                   " frames, more than the " + std::to_string(kMaxFramesPerCommand) +
                   " one command takes (split the range into parts)");
}

std::string to_string(const FrameRange& r) {
  return std::to_string(r.first) + "-" + std::to_string(r.last);
}

}  // namespace accumcl
