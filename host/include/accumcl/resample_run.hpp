// Running a resampling plan (`accumcl resample`): decode the input frames on
// worker threads, accumulate them on the device through AccumBuffer, hand the
// finished output frames on in order. docs/resample.md, "Streaming".
#pragma once

#include "accumcl/accum_buffer.hpp"
#include "accumcl/device.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/resample_plan.hpp"

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace accumcl {

// The most decoding threads a run takes (ResampleRun::decode_threads,
// `--threads`). Each thread keeps two decoded frames in flight.
inline constexpr int kMaxResampleThreads = 64;

// The most decoded frames the mixer gathers before it accumulates them, one
// kernel launch per output for the whole batch (AccumBuffer::accum_from_many),
// and the most bytes of frames such a batch holds.
inline constexpr std::size_t kResampleBatchFrames = 8;
inline constexpr std::size_t kResampleBatchBytes = std::size_t{128} << 20;
// The batch for frames of `frame_bytes` bytes: kResampleBatchBytes /
// frame_bytes, at least 1 and at most kResampleBatchFrames: 8 frames of
// 1024^2 RGB floats (12.6 MB), 4 of 1920 x 1080 RGBA floats (33 MB), 1 of
// 4096 x 2160 RGBA floats (142 MB).
std::size_t resample_batch_frames(std::size_t frame_bytes);

// The decoding threads of a run: `requested` when it is 1 to
// kMaxResampleThreads; 0 chooses from the hardware (its thread count, clamped
// to 2..8). Throws InputError for anything else.
int resample_decode_threads(int requested);

struct ResampleStats {
  std::int64_t outputs = 0;
  std::int64_t inputs_decoded = 0;
  std::int64_t taps = 0;            // accumulate operations
  std::int64_t launches = 0;        // their kernel launches (up to AccumBuffer::kManyTaps taps each)
  std::size_t peak_ring_frames = 0; // most decoded frames held at once (<= 2 * decoding threads + batch - 1)
  double seconds = 0;               // wall time of the whole run
  double mix_seconds = 0;           // main thread in clear/accum/return/download (and their kernels)
  double wait_seconds = 0;          // main thread waiting for decoded frames
  // Parts of mix_seconds: waiting for a frame's ACCUM kernels to finish, and
  // RETURN + download of the completed outputs (the rest: enqueueing).
  double kernel_wait_seconds = 0;
  double download_seconds = 0;
  double store_seconds = 0;         // in run.store (handing outputs on: the writer's queue)
};

struct ResampleRun {
  AccumFormat accum = AccumFormat::Fp32;
  int decode_threads = 0;  // 1 to kMaxResampleThreads; 0: chosen from the hardware
  // The input pattern, to name files in messages (may be empty).
  std::string pattern;
  // Where the input frames come from, one of:
  //  - `files` set: frame j is read from frame_path(files, j) (read_image_into:
  //    straight into memory the device reads in place; 8-bit files stay
  //    bytes, accumulated as k/255 exactly as read_image converts them);
  //  - else `load`: returns frame j as an Image (copied once to the device).
  // Either is called once per frame, from worker threads. Every frame must
  // have the size and channel count of the first (InputError naming it), at
  // most 4 channels.
  std::string files;
  std::function<Image(std::int64_t)> load;
  // Receives output frame k (on the calling thread, in order).
  std::function<void(std::int64_t, Image&&)> store;
  // Called after each output with (done, total).
  std::function<void(std::int64_t, std::int64_t)> progress;
  // Called once the decoding threads exist and the first frames are queued,
  // before the device is asked for (resample_sequence with a device getter):
  // where the device opens on another thread, the time to begin. Loading
  // PoCL (dlopen of LLVM) holds the dynamic loader's TLS lock, which
  // pthread_create takes: threads created while it loads waited for it
  // (0.4 s under load: issue 30).
  std::function<void()> started;
};

// Runs the plans in order on the device: each output frame is CLEAR 0, then
// per tap ACCUM w (AccumBuffer::accum_from / accum_from_unorm8, reading the
// decoded input frame where it lies: the same arithmetic as upload + ACCUM;
// up to 8 taps of one output in one launch, accum_from_many, the same
// operations in the same order), then RETURN 1. Each input frame is decoded
// once and put on the device once. At most 2 * T + B - 1 decoded frames exist
// at once (T = resample_decode_threads(run.decode_threads), B =
// resample_batch_frames of the frame size): 2 * T in flight in the decoder,
// the one being taken included, and up to B - 1 gathered by the mixer.
ResampleStats resample_sequence(const Device& device, const std::vector<OutputPlan>& plans,
                                const ResampleRun& run);
// The same, with the device not yet at hand: the first input frames start
// decoding (the decoder's ring, 2 * T frames) before device() is called, so
// that their decoding overlaps opening the device (issue 30: a short job
// waited for PoCL before it read a frame). device() is called once, on the
// calling thread; what it throws ends the run.
ResampleStats resample_sequence(const std::function<const Device&()>& device, const std::vector<OutputPlan>& plans,
                                const ResampleRun& run);

}  // namespace accumcl
