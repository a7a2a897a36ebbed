// Sequence discovery: the frames of an input pattern on disk
// (resample_discover.hpp).
#include "accumcl/resample_discover.hpp"

#include "accumcl/error.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <set>
#include <system_error>
#include <vector>

namespace accumcl {
namespace fs = std::filesystem;

InputSequence discover_sequence(const std::string& pattern, const std::optional<FrameRange>& range) {
  if (!has_frame_placeholder(pattern))
    throw InputError("input pattern '" + pattern + "' has no frame placeholder (use #### or %04d)");
  const fs::path p(pattern);
  const std::string name = p.filename().string();
  if (!has_frame_placeholder(name))
    throw InputError("input pattern '" + pattern + "': the frame placeholder must be in the file name");
  const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");

  InputSequence seq;
  seq.pattern = pattern;
  if (range) {
    check_frame_count(*range, "input frames");  // each one is looked for on disk
    seq.range = *range;
    for (std::int64_t f = range->first; f <= range->last; ++f)
      if (!fs::exists(frame_path(pattern, f))) seq.missing.push_back(f);
    if (static_cast<std::int64_t>(seq.missing.size()) == seq.range.size())
      throw InputError("no input frame of '" + pattern + "' exists in " +
                       std::to_string(range->first) + "-" + std::to_string(range->last));
    return seq;
  }

  // The name with its placeholder replaced by a digit run; each candidate is
  // then checked against frame_path so that the padding matches too.
  const auto [before, after] = frame_pattern_parts(name);
  std::vector<std::int64_t> frames;
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InputError("input pattern '" + pattern + "': no directory " + dir.string());
  for (const fs::directory_entry& e : fs::directory_iterator(dir, ec)) {
    const std::string f = e.path().filename().string();
    if (f.size() <= before.size() + after.size() || f.compare(0, before.size(), before) != 0 ||
        f.compare(f.size() - after.size(), after.size(), after) != 0)
      continue;
    const std::string digits = f.substr(before.size(), f.size() - before.size() - after.size());
    // Padding zeros may run to kMaxFramePadding; the number itself is read
    // to 15 digits (exact in int64 and in double).
    if (digits.empty() ||
        !std::all_of(digits.begin(), digits.end(), [](unsigned char c) { return std::isdigit(c); }))
      continue;
    const std::size_t lead = std::min(digits.find_first_not_of('0'), digits.size() - 1);
    if (digits.size() - lead > 15) continue;
    const std::int64_t n = std::stoll(digits.substr(lead));
    if (fs::path(frame_path(pattern, n)).filename().string() != f) continue;
    frames.push_back(n);
  }
  if (frames.empty()) throw InputError("no input frames match '" + pattern + "'");
  std::sort(frames.begin(), frames.end());
  seq.range = {frames.front(), frames.back()};
  // f.0000 beside f.999999999 would otherwise be a billion missing frames.
  check_frame_count(seq.range, "the frames of '" + pattern + "' on disk, with the missing ones,");
  std::size_t i = 0;
  for (std::int64_t f = seq.range.first; f <= seq.range.last; ++f) {
    if (i < frames.size() && frames[i] == f) ++i;
    else seq.missing.push_back(f);
  }
  return seq;
}

std::vector<std::int64_t> frames_used(std::span<const OutputPlan> plans) {
  std::set<std::int64_t> used;
  for (const OutputPlan& plan : plans)
    for (const Tap& t : plan.taps) used.insert(t.frame);
  return {used.begin(), used.end()};
}

namespace {

std::string shape_text(const ImageSpec& s) {
  return std::to_string(s.width) + "x" + std::to_string(s.height) + " with " + std::to_string(s.channels) +
         (s.channels == 1 ? " channel" : " channels");
}

}  // namespace

ImageSpec check_input_headers(const std::string& pattern, const std::vector<std::int64_t>& frames) {
  ImageSpec first;
  std::int64_t first_frame = 0;
  for (std::size_t n = 0; n < frames.size(); ++n) {
    // read_image_spec names the path in its own messages (missing, unreadable).
    const ImageSpec s = read_image_spec(frame_path(pattern, frames[n]));
    if (s.channels < 1 || s.channels > 4)
      throw InputError(input_frame_text(pattern, frames[n]) + " has " + std::to_string(s.channels) +
                       " channels; resample handles 1 to 4");
    if (n == 0) {
      first = s;
      first_frame = frames[n];
    } else if (s.width != first.width || s.height != first.height || s.channels != first.channels) {
      throw InputError(input_frame_text(pattern, frames[n]) + " is " + shape_text(s) + ", " +
                       input_frame_text(pattern, first_frame) + " is " + shape_text(first) +
                       ": every input frame must have the size and channels of the first");
    }
  }
  return first;
}

}  // namespace accumcl
