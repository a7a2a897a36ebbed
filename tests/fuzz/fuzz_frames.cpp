// libFuzzer target: frame patterns (frame_path, has_frame_placeholder,
// frame_pattern_parts) and frame ranges (parse_frame_range, check_frame_count).
// Input: the first 8 bytes are a frame number, the rest a pattern; the whole
// input is also tried as a range "A-B". In the pattern, a byte 0x01 and the
// character after it stand for 40000 of that character, so that the fuzzer
// reaches lengths a command line allows (std::regex once overflowed the
// stack on "%000...0d" with tens of thousands of digits).
#include "fuzz_common.hpp"

#include "accumcl/frames.hpp"
#include "accumcl/image_io.hpp"

#include <cstring>

using namespace accumcl;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // Ranges.
  const std::string whole = fuzz::text_of(data, size);
  FrameRange r;
  if (fuzz::accepts([&] { r = parse_frame_range(whole); })) {
    FUZZ_CHECK(r.first <= r.last, whole);
    FUZZ_CHECK(r.first >= -kMaxFrameNumber && r.last <= kMaxFrameNumber, whole);
    FUZZ_CHECK(r.size() >= 1 && r.contains(r.first) && r.contains(r.last), whole);
    const std::string shown = to_string(r);
    FrameRange again;
    FUZZ_CHECK(fuzz::accepts([&] { again = parse_frame_range(shown); }), whole + " -> " + shown);
    FUZZ_CHECK(again.first == r.first && again.last == r.last, whole + " -> " + shown);
    fuzz::accepts([&] { check_frame_count(r, "--frames"); });
  }

  // Patterns.
  std::int64_t frame = 0;
  if (size >= sizeof frame) {
    std::memcpy(&frame, data, sizeof frame);
    data += sizeof frame;
    size -= sizeof frame;
  }
  std::string pattern = fuzz::text_of(data, size);
  if (const auto run = pattern.find('\x01'); run != std::string::npos && run + 1 < pattern.size())
    pattern.replace(run, 2, std::string(40000, pattern[run + 1]));
  bool has = false;
  const bool checked = fuzz::accepts([&] { has = has_frame_placeholder(pattern); });
  std::string path;
  if (!fuzz::accepts([&] { path = frame_path(pattern, frame); })) return 0;
  FUZZ_CHECK(checked && has, pattern);
  std::pair<std::string, std::string> parts;
  FUZZ_CHECK(fuzz::accepts([&] { parts = frame_pattern_parts(pattern); }), pattern);
  const auto& [before, after] = parts;
  FUZZ_CHECK(path.size() > before.size() + after.size(), pattern + " -> " + path);
  FUZZ_CHECK(path.compare(0, before.size(), before) == 0, pattern + " -> " + path);
  FUZZ_CHECK(path.compare(path.size() - after.size(), after.size(), after) == 0,
             pattern + " -> " + path);
  // The number between them is the frame, padded with zeros or spaces.
  const std::string number = path.substr(before.size(), path.size() - before.size() - after.size());
  const std::size_t lead = number.find_first_not_of(' ');
  FUZZ_CHECK(lead != std::string::npos, pattern + " -> " + path);
  FUZZ_CHECK(std::stoll(number.substr(lead)) == frame, pattern + " -> " + path);
  // Two frames get two names.
  if (frame != INT64_MAX) FUZZ_CHECK(frame_path(pattern, frame + 1) != path, pattern);
  return 0;
}
