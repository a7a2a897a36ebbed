#include "accumcl/resample.hpp"

#include "accumcl/error.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <filesystem>
#include <future>
#include <map>
#include <mutex>
#include <thread>
#include <utility>

namespace accumcl {
namespace fs = std::filesystem;

namespace {

bool parse_double(std::string_view text, double& out) {
  const std::string s(text);
  if (s.empty()) return false;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return end == s.c_str() + s.size() && std::isfinite(out);
}

// num/den for a decimal without exponent ("23.976" -> 23976/1000), so that
// frame times stay exact ratios of integers where the user typed such.
bool decimal_ratio(std::string_view text, double& num, double& den) {
  double v = 0;
  if (!parse_double(text, v)) return false;
  num = v;
  den = 1;
  const auto dot = text.find('.');
  if (dot == std::string_view::npos || text.find_first_of("eE") != std::string_view::npos) return true;
  const std::size_t decimals = text.size() - dot - 1;
  if (decimals > 9) return true;
  den = std::pow(10.0, static_cast<double>(decimals));
  num = std::round(v * den);
  return true;
}

// Rounding guard for times that should be exact ratios of integers.
constexpr double kTimeEps = 1e-9;

// The centre of output k in input-frame units: (k + offset) * in / out.
double centre_in_input_frames(const ResampleParams& p, std::int64_t k) {
  // (k + off) * (a/b) / (c/d) = (k + off) * a * d / (b * c)
  const double a = p.in_rate.num, b = p.in_rate.den, c = p.out_rate.num, d = p.out_rate.den;
  return (static_cast<double>(k) + p.shutter_offset) * a * d / (b * c);
}

}  // namespace

Rate parse_rate(std::string_view text) {
  Rate r;
  const auto slash = text.find('/');
  bool ok;
  if (slash == std::string_view::npos) {
    ok = decimal_ratio(text, r.num, r.den);
  } else {
    ok = parse_double(text.substr(0, slash), r.num) && parse_double(text.substr(slash + 1), r.den);
  }
  if (!ok || !(r.num > 0) || !(r.den > 0) || !std::isfinite(r.value()))
    throw InputError("bad frame rate '" + std::string(text) +
                     "': expected a number > 0 (240, 23.976 or 24000/1001)");
  return r;
}

std::string to_string(const Rate& r) {
  char buf[64];
  if (r.den == 1) std::snprintf(buf, sizeof buf, "%.10g", r.num);
  else if (std::round(r.num) == r.num && std::round(r.den) == r.den &&
           std::fmod(r.den, 10.0) != 0.0)
    std::snprintf(buf, sizeof buf, "%.10g/%.10g", r.num, r.den);
  else std::snprintf(buf, sizeof buf, "%.10g", r.value());
  return buf;
}

EdgeMode parse_edge_mode(std::string_view s) {
  if (s == "renormalize") return EdgeMode::Renormalize;
  if (s == "clamp") return EdgeMode::Clamp;
  if (s == "strict") return EdgeMode::Strict;
  throw InputError("unknown edge mode '" + std::string(s) + "' (use renormalize, clamp or strict)");
}

std::string to_string(EdgeMode e) {
  switch (e) {
    case EdgeMode::Renormalize: return "renormalize";
    case EdgeMode::Clamp: return "clamp";
    case EdgeMode::Strict: return "strict";
  }
  return "?";
}

bool InputSequence::exists(std::int64_t f) const {
  return range.contains(f) && !std::binary_search(missing.begin(), missing.end(), f);
}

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
    if (digits.empty() || digits.size() > 15 ||
        !std::all_of(digits.begin(), digits.end(), [](unsigned char c) { return std::isdigit(c); }))
      continue;
    const std::int64_t n = std::stoll(digits);
    if (fs::path(frame_path(pattern, n)).filename().string() != f) continue;
    frames.push_back(n);
  }
  if (frames.empty()) throw InputError("no input frames match '" + pattern + "'");
  std::sort(frames.begin(), frames.end());
  seq.range = {frames.front(), frames.back()};
  std::size_t i = 0;
  for (std::int64_t f = seq.range.first; f <= seq.range.last; ++f) {
    if (i < frames.size() && frames[i] == f) ++i;
    else seq.missing.push_back(f);
  }
  return seq;
}

double filter_time(const ResampleParams& p, std::int64_t input, std::int64_t output) {
  // t = j*(out/in) - (k + off) = (j*b*c - (k + off)*a*d) / (a*d), in = a/b, out = c/d:
  // an exact integer numerator for integer rates.
  const double a = p.in_rate.num, b = p.in_rate.den, c = p.out_rate.num, d = p.out_rate.den;
  const double num = static_cast<double>(input) * b * c - (static_cast<double>(output) + p.shutter_offset) * a * d;
  return num / (a * d);
}

std::vector<std::int64_t> support_frames(const Filter& filter, const ResampleParams& p,
                                         std::int64_t output) {
  const double x = centre_in_input_frames(p, output);
  std::vector<std::int64_t> frames;
  if (filter.is_comb()) {
    frames.push_back(static_cast<std::int64_t>(std::floor(x + 0.5 + kTimeEps)));
    return frames;
  }
  const double R = filter.radius();
  const double half = R * p.in_rate.value() / p.out_rate.value();  // radius in input frames
  if (!(half < 1e7))
    throw InputError("the filter's support spans " + std::to_string(2 * half) +
                     " input frames; use a narrower filter or a lower --in-rate");
  const auto lo = static_cast<std::int64_t>(std::floor(x - half)) - 1;
  const auto hi = static_cast<std::int64_t>(std::ceil(x + half)) + 1;
  for (std::int64_t j = lo; j <= hi; ++j) {
    const double t = filter_time(p, j, output);
    if (std::abs(t) > R) continue;
    if (filter.evaluate(t) != 0.0) frames.push_back(j);
  }
  return frames;
}

bool support_complete(const Filter& filter, const ResampleParams& p, const InputSequence& seq,
                      std::int64_t output) {
  for (std::int64_t j : support_frames(filter, p, output))
    if (!seq.range.contains(j)) return false;
  return true;
}

namespace {

// "input frame 7 (render/f.0007.exr)"; the pattern part only when there is one.
std::string frame_text(const std::string& pattern, std::int64_t frame) {
  std::string s = "input frame " + std::to_string(frame);
  if (!pattern.empty()) {
    try {
      s += " (" + frame_path(pattern, frame) + ")";
    } catch (const InputError&) {
    }
  }
  return s;
}


// The present frame nearest to j (ties to the earlier), or nullopt.
std::optional<std::int64_t> nearest_present(const InputSequence& seq, std::int64_t j) {
  for (std::int64_t d = 0; d <= seq.range.size(); ++d) {
    if (seq.exists(j - d)) return j - d;
    if (seq.exists(j + d)) return j + d;
  }
  return std::nullopt;
}

}  // namespace

OutputPlan plan_output(const Filter& filter, const ResampleParams& p, const InputSequence& seq,
                       std::int64_t output) {
  OutputPlan plan;
  plan.frame = output;
  const std::string who = "output frame " + std::to_string(output);
  const std::vector<std::int64_t> cand = support_frames(filter, p, output);

  if (filter.is_comb()) {
    std::int64_t j = cand.front();
    if (!seq.range.contains(j)) {
      if (p.edges == EdgeMode::Strict)
        throw InputError(who + " needs " + frame_text(seq.pattern, j) + ", outside the sequence's frames " +
                         to_string(seq.range) + " (--edges strict)");
      j = std::clamp(j, seq.range.first, seq.range.last);
    }
    if (!seq.exists(j)) {
      if (!p.allow_missing)
        throw InputError(frame_text(seq.pattern, j) + " is missing (needed by " + who +
                         "; --allow-missing skips missing frames)");
      const auto n = nearest_present(seq, j);
      if (!n) throw InputError(who + ": no input frame exists");
      j = *n;
    }
    plan.taps.push_back({j, 1.0});
    return plan;
  }

  if (cand.empty())
    throw InputError(who + ": no input frame lies within the filter's support (" + filter.spec() +
                     "); use a wider filter, a higher --in-rate or --filter comb");
  double full_sum = 0;
  std::map<std::int64_t, double> kept;  // frame -> summed h
  for (std::int64_t j : cand) {
    const double h = filter.evaluate(filter_time(p, j, output));
    full_sum += h;
    std::int64_t use = j;
    if (!seq.range.contains(j)) {
      if (p.edges == EdgeMode::Strict)
        throw InputError(who + ": its filter support reaches " + frame_text(seq.pattern, j) +
                         ", outside the sequence's frames " + to_string(seq.range) +
                         " (--edges strict)");
      if (p.edges == EdgeMode::Renormalize) continue;
      use = std::clamp(j, seq.range.first, seq.range.last);
    }
    if (!seq.exists(use)) {
      if (!p.allow_missing)
        throw InputError(frame_text(seq.pattern, use) + " is missing (needed by " + who +
                         "; --allow-missing skips missing frames)");
      continue;
    }
    kept[use] += h;
  }
  double kept_sum = 0;
  for (const auto& [j, h] : kept) kept_sum += h;
  if (!(full_sum > 0))
    throw InputError(who + ": the filter's weights at the input frame times sum to " +
                     std::to_string(full_sum) + "; use another filter or rate");
  if (kept.empty() || !(kept_sum > 0))
    throw InputError(who + ": none of the input frames in its support can be used");
  // Sum: the kept weights sum to 1. Exact: interior weights are h * out/in;
  // where frames were dropped, the kept ones are scaled to the same total.
  const double target = p.normalize == Normalize::Exact
                            ? full_sum * p.out_rate.value() / p.in_rate.value()
                            : 1.0;
  for (const auto& [j, h] : kept) plan.taps.push_back({j, h * target / kept_sum});
  return plan;
}

FrameRange default_output_frames(const Filter& filter, const ResampleParams& p,
                                 const InputSequence& seq, std::int64_t* dropped) {
  // centre_k = (k + off)/out in [first/in, last/in]  <=>  k in [first*out/in - off, last*out/in - off]
  const double a = p.in_rate.num, b = p.in_rate.den, c = p.out_rate.num, d = p.out_rate.den;
  const double lo = static_cast<double>(seq.range.first) * b * c / (a * d) - p.shutter_offset;
  const double hi = static_cast<double>(seq.range.last) * b * c / (a * d) - p.shutter_offset;
  FrameRange r{static_cast<std::int64_t>(std::ceil(lo - kTimeEps * std::max(1.0, std::abs(lo)))),
               static_cast<std::int64_t>(std::floor(hi + kTimeEps * std::max(1.0, std::abs(hi))))};
  const std::int64_t before = r.size();
  if (p.edges == EdgeMode::Strict) {
    while (r.first <= r.last && !support_complete(filter, p, seq, r.first)) ++r.first;
    while (r.last >= r.first && !support_complete(filter, p, seq, r.last)) --r.last;
  }
  if (dropped) *dropped = before - r.size();
  return r;
}

std::vector<OutputPlan> plan_outputs(const Filter& filter, const ResampleParams& p,
                                     const InputSequence& seq, const FrameRange& outputs) {
  std::vector<OutputPlan> plans;
  plans.reserve(static_cast<std::size_t>(outputs.size()));
  for (std::int64_t k = outputs.first; k <= outputs.last; ++k)
    plans.push_back(plan_output(filter, p, seq, k));
  return plans;
}

// --- streaming --------------------------------------------------------------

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

// Decodes frames on worker threads, in submission order.
class DecodePool {
 public:
  DecodePool(int threads, std::function<Decoded(std::int64_t)> load) : load_(std::move(load)) {
    for (int i = 0; i < threads; ++i) workers_.emplace_back([this] { work(); });
  }
  ~DecodePool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    for (std::thread& t : workers_) t.join();
  }
  std::future<Decoded> submit(std::int64_t frame) {
    std::promise<Decoded> promise;
    std::future<Decoded> future = promise.get_future();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      jobs_.emplace_back(frame, std::move(promise));
    }
    cv_.notify_one();
    return future;
  }

 private:
  void work() {
    for (;;) {
      std::pair<std::int64_t, std::promise<Decoded>> job;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        cv_.wait(lock, [this] { return stop_ || !jobs_.empty(); });
        if (stop_) return;
        job = std::move(jobs_.front());
        jobs_.pop_front();
      }
      try {
        job.second.set_value(load_(job.first));
      } catch (...) {
        job.second.set_exception(std::current_exception());
      }
    }
  }

  std::function<Decoded(std::int64_t)> load_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::pair<std::int64_t, std::promise<Decoded>>> jobs_;
  std::vector<std::thread> workers_;
  bool stop_ = false;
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

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

}  // namespace

ResampleStats resample_sequence(const Device& device, const std::vector<OutputPlan>& plans,
                                const ResampleRun& run) {
  const Clock::time_point start = Clock::now();
  ResampleStats stats;
  if (plans.empty()) return stats;
  if (run.files.empty() && !run.load) throw InputError("resample: no input frames (files or load)");

  // Each input frame with the outputs (plan indices, increasing) that use it,
  // in the order of their first use.
  struct Use {
    std::size_t plan;
    double weight;
  };
  std::map<std::int64_t, std::vector<Use>> uses;
  for (std::size_t i = 0; i < plans.size(); ++i)
    for (const Tap& t : plans[i].taps) uses[t.frame].push_back({i, t.weight});
  std::vector<std::int64_t> order;
  order.reserve(uses.size());
  for (const auto& [frame, u] : uses) order.push_back(frame);
  std::stable_sort(order.begin(), order.end(), [&](std::int64_t x, std::int64_t y) {
    return uses[x].front().plan < uses[y].front().plan;
  });
  // The last input frame (position in `order`) each output needs.
  std::vector<std::size_t> last_input(plans.size(), 0);
  for (std::size_t n = 0; n < order.size(); ++n)
    for (const Use& u : uses[order[n]]) last_input[u.plan] = std::max(last_input[u.plan], n);

  int threads = run.decode_threads;
  if (threads <= 0) threads = static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 2u, 8u));
  // The ring: decoded (or decoding) frames ahead of the one being mixed.
  const std::size_t ring = static_cast<std::size_t>(2 * threads);
  // Declared before everything that holds its blocks (destroyed after them).
  BlockPool blocks(ring + 2);
  const std::string name_pattern = run.pattern.empty() ? run.files : run.pattern;
  std::function<Decoded(std::int64_t)> load;
  if (!run.files.empty()) {
    load = [&blocks, files = run.files](std::int64_t j) {
      const std::string path = frame_path(files, j);
      Decoded d;
      // The channel count is checked below, where every loader's frames arrive.
      const ImageSpec spec = read_image_into(path, [&](const ImageSpec&, std::size_t bytes) {
        d.block = blocks.acquire(bytes);
        d.bytes = bytes;
        return d.block.data();
      });
      d.width = spec.width;
      d.height = spec.height;
      d.channels = spec.channels;
      d.unorm8 = !spec.is_float;
      return d;
    };
  } else {
    load = [&blocks, &run](std::int64_t j) {
      const Image img = run.load(j);
      Decoded d;
      d.width = img.width;
      d.height = img.height;
      d.channels = img.channels;
      d.bytes = img.pixels.size() * sizeof(float);
      d.block = blocks.acquire(d.bytes);
      if (d.bytes) std::memcpy(d.block.data(), img.pixels.data(), d.bytes);
      return d;
    };
  }
  QueueDrain drain{device};
  DecodePool pool(threads, load);
  std::deque<std::pair<std::int64_t, std::future<Decoded>>> pending;
  std::size_t submitted = 0;

  // One accumulation buffer per output being mixed; an output is active from
  // its first input frame to its last, so at most the support's span in
  // output frames (+1) are active at once.
  std::map<std::size_t, std::unique_ptr<AccumBuffer>> active;
  std::vector<std::unique_ptr<AccumBuffer>> spare;
  std::size_t next_store = 0;
  std::map<std::size_t, Image> finished;
  AccumConfig config;
  config.accum = run.accum;
  config.color = ColorFormat::Fp32;
  bool have_config = false;

  for (std::size_t n = 0; n < order.size(); ++n) {
    while (submitted < order.size() && submitted < n + ring) {
      pending.emplace_back(order[submitted], pool.submit(order[submitted]));
      ++submitted;
    }
    const std::int64_t frame = pending.front().first;
    Clock::time_point t0 = Clock::now();
    Decoded img = pending.front().second.get();
    pending.pop_front();
    stats.wait_seconds += seconds_since(t0);
    ++stats.inputs_decoded;
    stats.peak_ring_frames = std::max(stats.peak_ring_frames, pending.size() + 1);

    t0 = Clock::now();
    if (!have_config) {
      if (img.channels < 1 || img.channels > 4)
        throw InputError(frame_text(name_pattern, frame) + " has " + std::to_string(img.channels) +
                         " channels; resample handles 1 to 4");
      config.width = img.width;
      config.height = img.height;
      config.channels = img.channels;
      have_config = true;
    } else if (img.width != config.width || img.height != config.height ||
               img.channels != config.channels) {
      throw InputError(frame_text(name_pattern, frame) + " is " + std::to_string(img.width) + "x" +
                       std::to_string(img.height) + "x" + std::to_string(img.channels) +
                       ", the sequence is " + std::to_string(config.width) + "x" +
                       std::to_string(config.height) + "x" + std::to_string(config.channels));
    }
    // The frame on the device, where it lies in host memory (no copy on a CPU
    // device); every output that uses it accumulates from it.
    cl::Buffer source;
    // Destroyed before `source` and `img`: when an exception leaves this
    // iteration, no kernel still reads the frame's memory once it is released.
    QueueDrain frame_drain{device};
    try {
      source = cl::Buffer(device.context(), CL_MEM_READ_ONLY | CL_MEM_USE_HOST_PTR, img.bytes,
                          img.block.data());
    } catch (const cl::Error& e) {
      rethrow_cl(e);
    }
    for (const Use& u : uses[frame]) {
      auto it = active.find(u.plan);
      if (it == active.end()) {
        std::unique_ptr<AccumBuffer> buf;
        if (!spare.empty()) {
          buf = std::move(spare.back());
          spare.pop_back();
        } else {
          buf = std::make_unique<AccumBuffer>(device, config);
        }
        buf->clear(0.0f);
        it = active.emplace(u.plan, std::move(buf)).first;
      }
      if (img.unorm8) it->second->accum_from_unorm8(source, static_cast<float>(u.weight));
      else it->second->accum_from(source, static_cast<float>(u.weight));
      ++stats.taps;
    }
    // Outputs whose last input this was are complete.
    for (auto it = active.begin(); it != active.end();) {
      if (last_input[it->first] == n) {
        it->second->ret(1.0f);
        finished.emplace(it->first, it->second->download_color());
        spare.push_back(std::move(it->second));
        it = active.erase(it);
      } else {
        ++it;
      }
    }
    // The frame's memory goes back to the pool once its kernels have run.
    try {
      device.queue().finish();
    } catch (const cl::Error& e) {
      rethrow_cl(e);
    }
    source = cl::Buffer();
    img = Decoded();
    stats.mix_seconds += seconds_since(t0);
    while (!finished.empty() && finished.begin()->first == next_store) {
      Image out = std::move(finished.begin()->second);
      finished.erase(finished.begin());
      if (run.store) run.store(plans[next_store].frame, std::move(out));
      ++next_store;
      ++stats.outputs;
      if (run.progress) run.progress(stats.outputs, static_cast<std::int64_t>(plans.size()));
    }
  }
  stats.seconds = seconds_since(start);
  return stats;
}

}  // namespace accumcl
