// Sequence discovery for `accumcl resample`: which frames of an input pattern
// exist on disk. docs/resample.md, "Which frames".
#pragma once

#include "accumcl/frames.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/resample_plan.hpp"

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace accumcl {

// Finds the frames of PATTERN on disk: every file in the pattern's directory
// whose name is frame_path(pattern, n) for an integer n >= 0. With `range`,
// only that range is used and every frame in it is expected. Throws
// InputError when nothing matches.
InputSequence discover_sequence(const std::string& pattern,
                                const std::optional<FrameRange>& range = std::nullopt);

// The input frames a run uses: every tap's frame, each once, increasing.
std::vector<std::int64_t> frames_used(std::span<const OutputPlan> plans);

// Reads the header (no pixels) of every frame frame_path(pattern, j) for j
// in `frames`, in order, and returns the first one's spec. Throws InputError
// naming the file at the first frame that cannot be read, has no or more than
// 4 channels, or differs from the first frame in width, height or channels:
// a run checks the whole sequence this way before it writes any output
// (docs/resample.md, "Bad frames").
ImageSpec check_input_headers(const std::string& pattern, const std::vector<std::int64_t>& frames);

}  // namespace accumcl
