// Planning a temporal resampling (`accumcl resample`): which input frames
// feed each output frame, and with which weights. Pure maths: no OpenCL, no
// image decoding; the frames are numbers. docs/resample.md.
//
// Times: input frame j lies at j / in_rate seconds, output frame k at
// (k + shutter_offset) / out_rate. The filter's time is in OUTPUT frames,
//   t_j = (j / in_rate - (k + offset) / out_rate) * out_rate,
// and input j is a tap of output k when |t_j| <= radius() and h(t_j) != 0.
// Weights: Normalize::Sum gives w_j = h(t_j) / sum h(t_i) (a still sequence
// is reproduced exactly); Normalize::Exact the quadrature weights
// w_j = h(t_j) * out_rate / in_rate. The comb takes the nearest input frame.
#pragma once

#include "accumcl/filter.hpp"
#include "accumcl/frames.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/schedule.hpp"

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace accumcl {

// A frame rate as a ratio num/den ("240", "23.976", "24000/1001").
struct Rate {
  double num = 0;
  double den = 1;
  double value() const { return num / den; }
};
// Throws InputError naming the text unless it is a finite rate > 0.
Rate parse_rate(std::string_view text);
std::string to_string(const Rate& r);

// What happens where a filter's support reaches past the sequence's ends:
// Renormalize: weights over the frames that exist; Clamp: the first/last frame
// stands in for the frames before/after it; Strict: such output frames are
// refused (left out of the default range, an error when asked for).
enum class EdgeMode { Renormalize, Clamp, Strict };
EdgeMode parse_edge_mode(std::string_view s);  // "renormalize" | "clamp" | "strict"
std::string to_string(EdgeMode e);

// The input frames: a range, and which frames inside it exist
// (discover_sequence, resample_discover.hpp, finds them on disk).
struct InputSequence {
  std::string pattern;  // for messages; may be empty
  FrameRange range;
  std::vector<std::int64_t> missing;  // sorted, inside range
  bool exists(std::int64_t f) const;
};

// How messages name an input frame: "input frame 7 (render/f.0007.exr)", the
// part in brackets only when `pattern` is a frame pattern.
std::string input_frame_text(const std::string& pattern, std::int64_t frame);

struct ResampleParams {
  Rate in_rate{240, 1};
  Rate out_rate{24, 1};
  double shutter_offset = 0;  // in output frames
  EdgeMode edges = EdgeMode::Renormalize;
  Normalize normalize = Normalize::Sum;
  bool allow_missing = false;
};

// t_j of input frame j for output frame k, in output frames.
double filter_time(const ResampleParams& p, std::int64_t input, std::int64_t output);

struct Tap {
  std::int64_t frame = 0;  // input frame number
  double weight = 0;
};

struct OutputPlan {
  std::int64_t frame = 0;   // output frame number
  std::vector<Tap> taps;    // increasing input frame, each frame once
};

// The input frames j (any integers, existing or not) that are taps of output
// k: |t_j| <= R and h(t_j) != 0, in increasing order; for the comb, the
// nearest input frame (ties go to the later one).
std::vector<std::int64_t> support_frames(const Filter& filter, const ResampleParams& p,
                                         std::int64_t output);

// True when every tap of output k lies inside the sequence's range.
bool support_complete(const Filter& filter, const ResampleParams& p, const InputSequence& seq,
                      std::int64_t output);

// The weights of output k. Throws InputError naming the frame for a missing
// input in the middle (unless allow_missing), an incomplete support under
// Strict, or a support with no usable frame.
OutputPlan plan_output(const Filter& filter, const ResampleParams& p, const InputSequence& seq,
                       std::int64_t output);

// The output frames produced by default: those whose centre
// (k + offset) / out_rate lies within [first / in_rate, last / in_rate];
// under Strict, further narrowed to those whose support is complete.
// `dropped` (optional) receives how many Strict left out.
FrameRange default_output_frames(const Filter& filter, const ResampleParams& p,
                                 const InputSequence& seq, std::int64_t* dropped = nullptr);

std::vector<OutputPlan> plan_outputs(const Filter& filter, const ResampleParams& p,
                                     const InputSequence& seq, const FrameRange& outputs);

}  // namespace accumcl
