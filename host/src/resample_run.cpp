// The runner (resample_run.hpp): decode the input frames on worker threads,
// accumulate them on the device, hand the finished output frames on in order.
#include "accumcl/resample_run.hpp"

#include "accumcl/error.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/work_queue.hpp"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <mutex>
#include <new>
#include <optional>
#include <thread>
#include <utility>

namespace accumcl {

int resample_decode_threads(int requested) {
  if (requested == 0)
    return static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 2u, 8u));
  if (requested < 1 || requested > kMaxResampleThreads)
    throw InputError("resample: " + std::to_string(requested) + " decoding threads: expected 1 to " +
                     std::to_string(kMaxResampleThreads) + " (0: from the hardware)");
  return requested;
}

std::size_t resample_batch_frames(std::size_t frame_bytes) {
  const std::size_t fit = frame_bytes == 0 ? kResampleBatchFrames : kResampleBatchBytes / frame_bytes;
  return std::clamp<std::size_t>(fit, 1, kResampleBatchFrames);
}

namespace {

// Page-aligned host memory for decoded frames, recycled: a fresh 3-12 MB
// allocation per frame costs page faults and zeroing on every frame, and the
// alignment lets the OpenCL implementation use the memory in place
// (CL_MEM_USE_HOST_PTR; PoCL does so for CPU devices).
class BlockPool {
 public:
  static constexpr std::size_t kAlign = 4096;
  class Block {
   public:
    Block() = default;
    Block(BlockPool* pool, void* ptr, std::size_t bytes) : pool_(pool), ptr_(ptr), bytes_(bytes) {}
    Block(Block&& o) noexcept { *this = std::move(o); }
    Block& operator=(Block&& o) noexcept {
      if (this != &o) {
        reset();
        pool_ = std::exchange(o.pool_, nullptr);
        ptr_ = std::exchange(o.ptr_, nullptr);
        bytes_ = std::exchange(o.bytes_, 0);
      }
      return *this;
    }
    Block(const Block&) = delete;
    Block& operator=(const Block&) = delete;
    ~Block() { reset(); }
    void* data() const { return ptr_; }
    std::size_t bytes() const { return bytes_; }

   private:
    void reset() {
      if (ptr_) pool_->give_back(ptr_, bytes_);
      ptr_ = nullptr;
    }
    BlockPool* pool_ = nullptr;
    void* ptr_ = nullptr;
    std::size_t bytes_ = 0;
  };

  explicit BlockPool(std::size_t keep) : keep_(keep) {}
  BlockPool(const BlockPool&) = delete;
  BlockPool& operator=(const BlockPool&) = delete;
  ~BlockPool() {
    for (const auto& [ptr, bytes] : free_) std::free(ptr);
  }
  // At least `bytes` bytes (a multiple of kAlign).
  Block acquire(std::size_t bytes) {
    const std::size_t size = (std::max<std::size_t>(bytes, 1) + kAlign - 1) / kAlign * kAlign;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (auto it = free_.begin(); it != free_.end(); ++it)
        if (it->second == size) {
          void* p = it->first;
          free_.erase(it);
          return Block(this, p, size);
        }
    }
    void* p = std::aligned_alloc(kAlign, size);
    if (!p) throw std::bad_alloc();
    return Block(this, p, size);
  }

 private:
  void give_back(void* ptr, std::size_t bytes) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (free_.size() < keep_) free_.emplace_back(ptr, bytes);
    else std::free(ptr);
  }
  std::size_t keep_;
  std::mutex mutex_;
  std::vector<std::pair<void*, std::size_t>> free_;
};

// A decoded input frame as it lies in memory: bytes k (read as k/255) or floats.
struct Decoded {
  int width = 0, height = 0, channels = 0;
  bool unorm8 = false;
  std::size_t bytes = 0;  // width * height * channels * (1 or 4)
  BlockPool::Block block;
};

// Waits for the queue on the way out, so that no kernel still reads a frame's
// memory when it is freed (also when an exception unwinds).
struct QueueDrain {
  const Device& device;
  ~QueueDrain() {
    try {
      device.queue().finish();
    } catch (...) {
    }
  }
};

void finish_queue(const Device& device) {
  try {
    device.queue().finish();
  } catch (const cl::Error& e) {
    rethrow_cl(e);
  }
}

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// --- step 1: the order of the inputs -------------------------------------------

// Each input frame with the outputs (plan indices, increasing) that use it,
// in the order of their first use.
struct InputOrder {
  struct Use {
    std::size_t plan;
    double weight;
  };
  std::vector<std::int64_t> frames;               // decoded in this order
  std::map<std::int64_t, std::vector<Use>> uses;  // frame -> its uses
  std::vector<std::size_t> last_input;            // per plan: position in `frames` of its last input
};

InputOrder order_inputs(const std::vector<OutputPlan>& plans) {
  InputOrder in;
  for (std::size_t i = 0; i < plans.size(); ++i)
    for (const Tap& t : plans[i].taps) in.uses[t.frame].push_back({i, t.weight});
  in.frames.reserve(in.uses.size());
  for (const auto& [frame, u] : in.uses) in.frames.push_back(frame);
  std::stable_sort(in.frames.begin(), in.frames.end(), [&](std::int64_t x, std::int64_t y) {
    return in.uses.at(x).front().plan < in.uses.at(y).front().plan;
  });
  in.last_input.assign(plans.size(), 0);
  for (std::size_t n = 0; n < in.frames.size(); ++n)
    for (const InputOrder::Use& u : in.uses.at(in.frames[n]))
      in.last_input[u.plan] = std::max(in.last_input[u.plan], n);
  return in;
}

// --- step 2: decoding -----------------------------------------------------------

// Throws InputError naming input frame j when its float values hold a NaN or
// an infinity: a weighted mean of them is no value (NaN, or an infinity that
// a negative lobe turns into NaN), so the input is named here, where it is
// read, before any output uses it (issue 12 #9).
void check_finite(const Decoded& d, const std::string& name_pattern, std::int64_t j) {
  if (d.unorm8 || d.bytes == 0) return;
  const auto* v = static_cast<const std::uint32_t*>(d.block.data());
  const std::size_t n = d.bytes / sizeof(float);
  // Exponent all ones: NaN or infinity. One pass without branches (it
  // vectorises); the first such value is looked for only when there is one.
  std::uint32_t any = 0;
  for (std::size_t i = 0; i < n; ++i) any |= (v[i] & 0x7f800000u) == 0x7f800000u;
  if (!any) return;
  std::size_t first = n, count = 0, nans = 0;
  for (std::size_t i = 0; i < n; ++i)
    if ((v[i] & 0x7f800000u) == 0x7f800000u) {
      if (first == n) first = i;
      ++count;
      nans += (v[i] & 0x007fffffu) != 0;
    }
  const std::size_t c = static_cast<std::size_t>(std::max(d.channels, 1));
  const std::size_t pixel = first / c;
  const std::size_t w = static_cast<std::size_t>(std::max(d.width, 1));
  throw InputError(input_frame_text(name_pattern, j) + " holds " +
                   (nans > 0 ? std::to_string(nans) + " NaN" : std::string()) +
                   (nans > 0 && count > nans ? " and " : "") +
                   (count > nans ? std::to_string(count - nans) + " infinite" : std::string()) +
                   " value(s), the first at x " + std::to_string(pixel % w) + ", y " +
                   std::to_string(pixel / w) + ", channel " + std::to_string(first % c) +
                   ": resample mixes finite values only");
}

// Reads input frame j into a block of `blocks`: from the files, or from run.load.
std::function<Decoded(std::int64_t)> frame_loader(const ResampleRun& run, BlockPool& blocks) {
  const std::string name_pattern = run.pattern.empty() ? run.files : run.pattern;
  if (!run.files.empty()) {
    return [&blocks, files = run.files, name_pattern](std::int64_t j) {
      const std::string path = frame_path(files, j);
      Decoded d;
      // The channel count is checked by the mixer, where every loader's frames arrive.
      const ImageSpec spec = read_image_into(path, [&](const ImageSpec&, std::size_t bytes) {
        d.block = blocks.acquire(bytes);
        d.bytes = bytes;
        return d.block.data();
      });
      d.width = spec.width;
      d.height = spec.height;
      d.channels = spec.channels;
      d.unorm8 = !spec.is_float;
      check_finite(d, name_pattern, j);
      return d;
    };
  }
  return [&blocks, &run, name_pattern](std::int64_t j) {
    const Image img = run.load(j);
    Decoded d;
    d.width = img.width;
    d.height = img.height;
    d.channels = img.channels;
    d.bytes = img.pixels.size() * sizeof(float);
    d.block = blocks.acquire(d.bytes);
    if (d.bytes) std::memcpy(d.block.data(), img.pixels.data(), d.bytes);
    check_finite(d, name_pattern, j);
    return d;
  };
}

// Decodes the frames in order on worker threads, a bounded ring ahead of the
// one being mixed: 2 * threads frames in flight, the one handed out included
// (the consumer drops it before asking for the next).
class Decoder {
 public:
  Decoder(const ResampleRun& run, const std::vector<std::int64_t>& frames, int threads)
      : frames_(frames),
        blocks_(2 * static_cast<std::size_t>(threads) + kResampleBatchFrames + 1),
        load_(frame_loader(run, blocks_)),
        queue_(threads, 2 * static_cast<std::size_t>(threads)) {}

  // Queues frames until the ring is full (or every frame is queued).
  void fill() {
    while (submitted_ < frames_.size() && !queue_.full()) {
      const std::int64_t j = frames_[submitted_++];
      queue_.submit([this, j] { return load_(j); });
    }
  }

  // The next frame, waiting for it; queues the ones behind it first.
  // `held`: the decoded frames the mixer holds, counted in the peak.
  Decoded next(ResampleStats& stats, std::size_t held) {
    fill();
    const Clock::time_point t0 = Clock::now();
    Decoded d = queue_.next();
    stats.wait_seconds += seconds_since(t0);
    ++stats.inputs_decoded;
    stats.peak_ring_frames = std::max(stats.peak_ring_frames, queue_.in_flight() + 1 + held);
    return d;
  }

 private:
  const std::vector<std::int64_t>& frames_;
  std::size_t submitted_ = 0;
  BlockPool blocks_;  // outlives the tasks and results that hold its blocks
  std::function<Decoded(std::int64_t)> load_;
  WorkQueue<Decoded> queue_;  // last: destroyed (tasks dropped, workers joined) first
};

// --- step 3: mixing on the device -------------------------------------------------

// The outputs being mixed, one AccumBuffer each; an output is open from its
// first input frame to its last, so at most the support's span in output
// frames (+1) are open at once. Completed outputs wait here until every
// output before them is complete.
//
// The decoded frames are taken in batches of up to batch_frames() frames
// (kResampleBatchFrames, fewer for large frames): each output that uses frames
// of a batch accumulates them in one kernel launch (AccumBuffer::accum_from_many,
// in the order the frames came: the same operations in the same order as one
// launch per frame, so the same bits), and the batch ends early at a frame
// that completes an output, so that no output waits for frames it does not
// use.
class Mixer {
 public:
  Mixer(const Device& device, AccumFormat accum, const InputOrder& inputs, std::string name_pattern)
      : device_(device), inputs_(inputs), name_pattern_(std::move(name_pattern)) {
    config_.accum = accum;
    config_.color = ColorFormat::Fp32;
    closes_.assign(inputs.frames.size(), false);
    for (std::size_t n : inputs.last_input) closes_[n] = true;
  }
  Mixer(const Mixer&) = delete;
  Mixer& operator=(const Mixer&) = delete;
  // No kernel still reads a batch frame's memory when it is released (also
  // when an exception unwinds the run).
  ~Mixer() {
    try {
      device_.queue().finish();
    } catch (...) {
    }
  }

  // Decoded frames the mixer holds (the batch being gathered).
  std::size_t held() const { return batch_.size(); }

  // Takes input frame frames[n] (`img`) into the batch; mixes the batch when
  // it is full, when frames[n] is the last input of an output, or at the last
  // frame.
  void mix(std::size_t n, Decoded img, ResampleStats& stats) {
    const std::int64_t frame = inputs_.frames[n];
    check_format(frame, img);
    Held h{n, std::move(img), {}};
    try {
      // The frame on the device, where it lies in host memory (no copy on a
      // CPU device); every output that uses it accumulates from it.
      h.source = cl::Buffer(device_.context(), CL_MEM_READ_ONLY | CL_MEM_USE_HOST_PTR, h.img.bytes,
                            h.img.block.data());
    } catch (const cl::Error& e) {
      rethrow_cl(e);
    }
    batch_.push_back(std::move(h));
    if (batch_.size() >= batch_limit_ || closes_[n] || n + 1 == inputs_.frames.size()) flush(stats);
  }

  struct Output {
    std::size_t plan;  // index in the plans
    Image image;
  };
  // The next output in plan order, once it is complete; nullopt before.
  std::optional<Output> next_output() {
    if (finished_.empty() || finished_.begin()->first != next_) return std::nullopt;
    Output out{next_++, std::move(finished_.begin()->second)};
    finished_.erase(finished_.begin());
    return out;
  }

 private:
  struct Held {
    std::size_t n;  // position in inputs_.frames
    Decoded img;
    cl::Buffer source;
  };

  // Every output that uses frames of the batch accumulates them (in batch
  // order, kManyTaps at a time, 8-bit and float frames apart), the outputs
  // whose last input is in the batch are completed, and the batch's frames
  // are released once their kernels have run.
  void flush(ResampleStats& stats) {
    struct Use {
      const cl::Buffer* source;
      float weight;
      bool unorm8;
    };
    std::map<std::size_t, std::vector<Use>> per_plan;  // plan index -> its taps in this batch, in order
    for (const Held& h : batch_)
      for (const InputOrder::Use& u : inputs_.uses.at(inputs_.frames[h.n]))
        per_plan[u.plan].push_back({&h.source, static_cast<float>(u.weight), h.img.unorm8});
    for (const auto& [plan, uses] : per_plan) {
      AccumBuffer& buf = open(plan);
      for (std::size_t a = 0; a < uses.size();) {
        // A run of taps of one kind, at most kManyTaps.
        std::size_t b = a + 1;
        while (b < uses.size() && b - a < AccumBuffer::kManyTaps && uses[b].unorm8 == uses[a].unorm8) ++b;
        const cl::Buffer* src[AccumBuffer::kManyTaps];
        float w[AccumBuffer::kManyTaps];
        for (std::size_t k = a; k < b; ++k) {
          src[k - a] = uses[k].source;
          w[k - a] = uses[k].weight;
        }
        buf.accum_from_many(src, w, b - a, uses[a].unorm8);
        stats.taps += static_cast<std::int64_t>(b - a);
        ++stats.launches;
        a = b;
      }
    }
    complete(batch_.back().n, stats);
    // The frames' memory goes back to the pool once their kernels have run.
    const Clock::time_point t0 = Clock::now();
    finish_queue(device_);
    stats.kernel_wait_seconds += seconds_since(t0);
    batch_.clear();
  }

  // The first frame fixes the size and channels (and the batch size); every
  // other must match.
  void check_format(std::int64_t frame, const Decoded& img) {
    if (!have_config_) {
      if (img.channels < 1 || img.channels > 4)
        throw InputError(input_frame_text(name_pattern_, frame) + " has " + std::to_string(img.channels) +
                         " channels; resample handles 1 to 4");
      config_.width = img.width;
      config_.height = img.height;
      config_.channels = img.channels;
      batch_limit_ = resample_batch_frames(img.bytes);
      have_config_ = true;
    } else if (img.width != config_.width || img.height != config_.height ||
               img.channels != config_.channels) {
      throw InputError(input_frame_text(name_pattern_, frame) + " is " + std::to_string(img.width) + "x" +
                       std::to_string(img.height) + "x" + std::to_string(img.channels) +
                       ", the sequence is " + std::to_string(config_.width) + "x" +
                       std::to_string(config_.height) + "x" + std::to_string(config_.channels));
    }
  }

  // The buffer of output `plan`, opened (CLEAR 0) at its first input.
  AccumBuffer& open(std::size_t plan) {
    auto it = active_.find(plan);
    if (it == active_.end()) {
      std::unique_ptr<AccumBuffer> buf;
      if (!spare_.empty()) {
        buf = std::move(spare_.back());
        spare_.pop_back();
      } else {
        buf = std::make_unique<AccumBuffer>(device_, config_);
      }
      buf->clear(0.0f);
      it = active_.emplace(plan, std::move(buf)).first;
    }
    return *it->second;
  }

  // RETURN 1 and download for the outputs whose last input is frames[n] or
  // an earlier one.
  void complete(std::size_t n, ResampleStats& stats) {
    for (auto it = active_.begin(); it != active_.end();) {
      if (inputs_.last_input[it->first] <= n) {
        const Clock::time_point t0 = Clock::now();
        it->second->ret(1.0f);
        finished_.emplace(it->first, it->second->download_color());
        stats.download_seconds += seconds_since(t0);
        spare_.push_back(std::move(it->second));
        it = active_.erase(it);
      } else {
        ++it;
      }
    }
  }

  const Device& device_;
  const InputOrder& inputs_;
  const std::string name_pattern_;
  AccumConfig config_;
  bool have_config_ = false;
  std::size_t batch_limit_ = 1;
  std::vector<bool> closes_;  // per input position: the last input of some output
  std::map<std::size_t, std::unique_ptr<AccumBuffer>> active_;  // plan index -> its buffer
  std::vector<std::unique_ptr<AccumBuffer>> spare_;
  std::map<std::size_t, Image> finished_;  // plan index -> its frame
  std::size_t next_ = 0;                   // the next plan index next_output() gives
  std::vector<Held> batch_;                // last: released first (after the destructor's finish)
};

// --- step 4: handing on ------------------------------------------------------------

void hand_on(Mixer& mixer, const std::vector<OutputPlan>& plans, const ResampleRun& run,
             ResampleStats& stats) {
  while (std::optional<Mixer::Output> out = mixer.next_output()) {
    const Clock::time_point t0 = Clock::now();
    if (run.store) run.store(plans[out->plan].frame, std::move(out->image));
    stats.store_seconds += seconds_since(t0);
    ++stats.outputs;
    if (run.progress) run.progress(stats.outputs, static_cast<std::int64_t>(plans.size()));
  }
}

}  // namespace

ResampleStats resample_sequence(const Device& device, const std::vector<OutputPlan>& plans,
                                const ResampleRun& run) {
  return resample_sequence([&device]() -> const Device& { return device; }, plans, run);
}

ResampleStats resample_sequence(const std::function<const Device&()>& get_device,
                                const std::vector<OutputPlan>& plans, const ResampleRun& run) {
  const Clock::time_point start = Clock::now();
  ResampleStats stats;
  if (plans.empty()) return stats;
  if (run.files.empty() && !run.load) throw InputError("resample: no input frames (files or load)");

  const InputOrder inputs = order_inputs(plans);
  const int threads = resample_decode_threads(run.decode_threads);
  // EXR frames decode one per worker thread; OpenEXR's own pool (used for
  // the layouts decoded through Imf::InputFile) gets the hardware threads
  // the workers leave, none on a machine with no more cores than workers.
  set_exr_decode_threads(std::max(0, static_cast<int>(std::thread::hardware_concurrency()) - threads));
  Decoder decoder(run, inputs.frames, threads);
  decoder.fill();  // the first frames decode while the device opens
  if (run.started) run.started();
  const Device& device = get_device();
  QueueDrain drain{device};  // destroyed before the decoder: no kernel reads a block it frees
  Mixer mixer(device, run.accum, inputs, run.pattern.empty() ? run.files : run.pattern);
  for (std::size_t n = 0; n < inputs.frames.size(); ++n) {
    Decoded img = decoder.next(stats, mixer.held());
    const Clock::time_point t0 = Clock::now();
    mixer.mix(n, std::move(img), stats);
    stats.mix_seconds += seconds_since(t0);
    hand_on(mixer, plans, run, stats);
  }
  stats.seconds = seconds_since(start);
  return stats;
}

}  // namespace accumcl
