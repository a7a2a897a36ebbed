// Sequence discovery for `accumcl resample`: which frames of an input pattern
// exist on disk. docs/resample.md, "Which frames".
#pragma once

#include "accumcl/image_io.hpp"
#include "accumcl/resample_plan.hpp"

#include <optional>
#include <string>

namespace accumcl {

// Finds the frames of PATTERN on disk: every file in the pattern's directory
// whose name is frame_path(pattern, n) for an integer n >= 0. With `range`,
// only that range is used and every frame in it is expected. Throws
// InputError when nothing matches.
InputSequence discover_sequence(const std::string& pattern,
                                const std::optional<FrameRange>& range = std::nullopt);

}  // namespace accumcl
