#include "accumcl/frame_writer.hpp"

#include "accumcl/error.hpp"

#include <algorithm>
#include <chrono>
#include <exception>
#include <stdexcept>
#include <thread>
#include <utility>

namespace accumcl {
namespace {

using Clock = std::chrono::steady_clock;
std::int64_t ns_since(Clock::time_point t0) {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - t0).count();
}

}  // namespace

int frame_writer_threads(int requested) {
  if (requested == 0) return static_cast<int>(std::clamp(std::thread::hardware_concurrency() / 2, 1u, 4u));
  if (requested < 1 || requested > kMaxFrameWriterThreads)
    throw InputError("--write-threads: expected 1 to " + std::to_string(kMaxFrameWriterThreads) +
                     " (0: from the hardware), got " + std::to_string(requested));
  return requested;
}

std::size_t frame_writer_in_flight(std::uint64_t frame_bytes, int threads) {
  const std::uint64_t fit = frame_bytes == 0 ? kFrameWriterBytes : kFrameWriterBytes / frame_bytes;
  return static_cast<std::size_t>(std::min<std::uint64_t>(fit, 2 * static_cast<std::uint64_t>(std::max(threads, 1))));
}

FrameWriter::FrameWriter(int threads, std::size_t in_flight) : threads_(threads), in_flight_(in_flight) {
  if (threads < 1) throw std::invalid_argument("FrameWriter: threads must be at least 1");
  if (in_flight_ > 0) queue_ = std::make_unique<WorkQueue<void>>(std::min<int>(threads, static_cast<int>(in_flight_)), in_flight_);
}

FrameWriter::~FrameWriter() = default;

// Encodes the frame's files (unless an earlier frame failed), waits for its
// turn, writes them, and passes the turn on, also when it fails.
void FrameWriter::write_frame(std::uint64_t seq, std::vector<File>& files) {
  std::exception_ptr failure;
  std::vector<EncodedImage> encoded;
  std::int64_t busy = 0;
  bool skip = false;
  {
    std::lock_guard lock(mutex_);
    skip = failed_;
  }
  if (!skip) {
    const Clock::time_point t0 = Clock::now();
    try {
      encoded.reserve(files.size());
      for (File& f : files) {
        encoded.push_back(encode_image(f.path, std::move(f.image), f.options));
        f.image = Image();  // encoded: its pixels are no longer needed
      }
    } catch (...) {
      failure = std::current_exception();
    }
    busy += ns_since(t0);
  }
  std::unique_lock lock(mutex_);
  turn_.wait(lock, [&] { return next_write_ == seq; });
  skip = failed_;
  lock.unlock();
  if (!failure && !skip) {
    const Clock::time_point t0 = Clock::now();
    try {
      for (const EncodedImage& e : encoded) write_encoded(e);
    } catch (...) {
      failure = std::current_exception();
    }
    busy += ns_since(t0);
  }
  busy_ns_ += busy;
  lock.lock();
  if (failure) failed_ = true;
  ++next_write_;
  lock.unlock();
  turn_.notify_all();
  if (failure) std::rethrow_exception(failure);
}

namespace {
// Adds the time from its construction to `total` (also when unwinding).
struct FrameWriterTimer {
  double& total;
  Clock::time_point t0 = Clock::now();
  ~FrameWriterTimer() { total += static_cast<double>(ns_since(t0)) * 1e-9; }
};
}  // namespace

void FrameWriter::push(std::vector<File> files) {
  const std::uint64_t seq = pushed_++;
  if (!queue_) {
    FrameWriterTimer timer{wait_seconds_};
    write_frame(seq, files);
    return;
  }
  {
    // Takes the frames that are done (rethrowing a failure at once) and,
    // while in_flight frames are still going, waits for the oldest.
    FrameWriterTimer timer{wait_seconds_};
    while (queue_->full() || queue_->ready()) queue_->next();
  }
  queue_->submit([this, seq, files = std::move(files)]() mutable { write_frame(seq, files); });
}

void FrameWriter::finish() {
  if (!queue_) return;
  FrameWriterTimer timer{wait_seconds_};
  queue_->finish();
}

}  // namespace accumcl
