// Writes frames on worker threads while the caller renders the next ones:
// `accumcl render` and `resample` (docs/render.md, "Writing frames").
//
//   FrameWriter w(threads, in_flight);
//   w.push({{path, std::move(image), options}});  // at once, unless in_flight frames are queued
//   w.finish();                          // waits for them; rethrows the first failure
//
// Each frame pushed (one or more files) is encoded on a worker, several
// frames at once on several workers (an EXR's chunks also on OpenEXR's own
// threads), and then written under its names one frame at a time, in the
// order pushed: a frame's files are renamed into place after every file
// pushed before it, so the frames on disk are always the first ones pushed
// (atomically each: accumcl/output_file.hpp), and an interrupt finds at
// most one frame's write under way, as when each was written at once.
//
// A failed write is rethrown, with its type, by the next push() or by
// finish(); the frames pushed after it are not written. With in_flight 0
// there is no worker: push() writes the frame before it returns.
//
// Threads: push(), finish() and the queries belong to one thread.
// Destruction waits for the frames being encoded or written (they are
// written) and drops those not started.
#pragma once

#include "accumcl/image_io.hpp"
#include "accumcl/work_queue.hpp"

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace accumcl {

// The frames a writer holds in memory: queued, being encoded or written.
inline constexpr std::uint64_t kFrameWriterBytes = std::uint64_t(256) << 20;
inline constexpr int kMaxFrameWriterThreads = 16;

// Worker threads for `requested` (0: from the hardware, half its threads,
// 1 to 4; else 1 to kMaxFrameWriterThreads, InputError otherwise).
int frame_writer_threads(int requested);
// Frames in flight for frames of `frame_bytes` bytes each: as many as
// kFrameWriterBytes holds, at most 2 * threads; 0 (write at once) when not
// even one frame fits beside the one being rendered.
std::size_t frame_writer_in_flight(std::uint64_t frame_bytes, int threads);

class FrameWriter {
 public:
  struct File {
    std::string path;
    Image image;
    WriteOptions options;
  };

  // threads >= 1 (std::invalid_argument otherwise; unused when in_flight is 0).
  FrameWriter(int threads, std::size_t in_flight);
  FrameWriter(const FrameWriter&) = delete;
  FrameWriter& operator=(const FrameWriter&) = delete;
  ~FrameWriter();

  // Queues one frame's files, written in this order; waits first while
  // in_flight frames are queued. Rethrows an earlier write's failure.
  void push(std::vector<File> files);
  // Waits for every frame pushed; rethrows the first failure.
  void finish();

  std::size_t in_flight() const { return in_flight_; }
  int threads() const { return in_flight_ ? threads_ : 0; }
  // Wall time of the frames' encoding and writing, summed over frames (on
  // the workers: beside the caller's work, several at once).
  double busy_seconds() const { return static_cast<double>(busy_ns_.load()) * 1e-9; }
  // Time push() and finish() waited for the workers (with in_flight 0: the
  // writes themselves).
  double wait_seconds() const { return wait_seconds_; }

 private:
  void write_frame(std::uint64_t seq, std::vector<File>& files);

  const int threads_;
  const std::size_t in_flight_;
  std::uint64_t pushed_ = 0;  // frames pushed (the caller's)
  double wait_seconds_ = 0;   // the caller's
  std::atomic<std::int64_t> busy_ns_{0};
  std::mutex mutex_;
  std::condition_variable turn_;
  std::uint64_t next_write_ = 0;  // the frame whose turn it is to be written (under mutex_)
  bool failed_ = false;           // a write failed: later frames are dropped (under mutex_)
  std::unique_ptr<WorkQueue<void>> queue_;  // last: destroyed (workers joined) first
};

}  // namespace accumcl
