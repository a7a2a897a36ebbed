// accumcl resample: turns an oversampled frame sequence into the final frame
// rate with a temporal filter (docs/resample.md).
#include "command.hpp"
#include "progress.hpp"

#include "accumcl/accum_buffer.hpp"
#include "accumcl/device.hpp"
#include "accumcl/error.hpp"
#include "accumcl/filter.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/resample.hpp"
#include "accumcl/schedule.hpp"

#include <unistd.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <exception>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <optional>
#include <thread>

namespace accumcl::cli {
namespace {

struct Options {
  std::string in, out, in_rate, out_rate, filter;
  std::string edges = "renormalize";
  std::string normalize = "sum";
  std::string accum = "fp32";
  std::string in_frames, out_frames;
  double shutter_offset = 0;
  bool allow_missing = false;
  bool quiet = false;
  int device = -1;
  int threads = 0;
  int png_compression = 2;
  std::string exr_compression = "zip";
};

// Writes frames on one background thread (PNG/EXR encoding overlaps the next
// frame's decoding and mixing); at most two frames wait.
class Writer {
 public:
  Writer(std::string pattern, WriteOptions options)
      : pattern_(std::move(pattern)), options_(options), thread_([this] { work(); }) {}
  ~Writer() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    thread_.join();
  }
  void push(std::int64_t frame, Image&& image) {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [this] { return queue_.size() < 2 || error_; });
    if (error_) std::rethrow_exception(error_);
    queue_.emplace_back(frame, std::move(image));
    cv_.notify_all();
  }
  void finish() {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [this] { return (queue_.empty() && !busy_) || error_; });
    if (error_) std::rethrow_exception(error_);
  }

 private:
  void work() {
    for (;;) {
      std::pair<std::int64_t, Image> job;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        cv_.wait(lock, [this] { return stop_ || !queue_.empty(); });
        if (queue_.empty()) return;
        job = std::move(queue_.front());
        queue_.pop_front();
        busy_ = true;
      }
      std::exception_ptr err;
      try {
        write_image(frame_path(pattern_, job.first), job.second, options_);
      } catch (...) {
        err = std::current_exception();
      }
      {
        std::lock_guard<std::mutex> lock(mutex_);
        busy_ = false;
        if (err && !error_) error_ = err;
      }
      cv_.notify_all();
    }
  }

  std::string pattern_;
  WriteOptions options_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::deque<std::pair<std::int64_t, Image>> queue_;
  bool busy_ = false;
  bool stop_ = false;
  std::exception_ptr error_;
  std::thread thread_;
};

void check_output_pattern(const std::string& pattern) {
  if (!has_frame_placeholder(pattern))
    throw InputError("output pattern '" + pattern + "' has no frame placeholder (use #### or %04d)");
  check_image_extension(pattern);
}

// Decoders (OpenEXR's core library, libpng through OpenImageIO) allocate and
// free buffers of hundreds of kB to MB for every frame. With glibc's defaults
// those come from fresh mmap()s or trimmed heap pages each time: about 10,000
// page faults per 1024^2 float EXR frame. Keeping freed memory in one heap
// (docs/performance.md, "Resample": a fifth of the faults, 0.3-0.5 s less
// system time over 80 EXR frames) costs no extra peak memory here, where the
// same sizes repeat every frame.
void tune_allocator() {
#ifdef __GLIBC__
  mallopt(M_ARENA_MAX, 1);
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
}

int run(const Options& o) {
  tune_allocator();
  std::string filter_note;
  const std::shared_ptr<const Filter> filter = parse_filter(o.filter, &filter_note);
  ResampleParams p;
  p.in_rate = parse_rate(o.in_rate);
  p.out_rate = parse_rate(o.out_rate);
  p.edges = parse_edge_mode(o.edges);
  p.normalize = parse_normalize(o.normalize);
  p.allow_missing = o.allow_missing;
  if (!std::isfinite(o.shutter_offset))
    throw InputError("--shutter-offset: expected a finite number of output frames");
  p.shutter_offset = o.shutter_offset;
  const AccumFormat accum = parse_accum_format(o.accum);
  if (o.png_compression < 0 || o.png_compression > 9)
    throw InputError("--png-compression " + std::to_string(o.png_compression) +
                     ": expected a zlib level 1 to 9 (0: OpenImageIO's, 6)");
  static const char* const kExrCompressions[] = {"none", "rle", "zips", "zip", "piz"};
  if (std::find(std::begin(kExrCompressions), std::end(kExrCompressions), o.exr_compression) ==
      std::end(kExrCompressions))
    throw InputError("--exr-compression '" + o.exr_compression +
                     "': expected none, rle, zips, zip or piz (lossless)");
  check_output_pattern(o.out);
  {
    // The same files under another spelling (#### and %04d, ./a and a) too.
    std::error_code ec;
    const auto probe = [&](const std::string& pattern) {
      return std::filesystem::weakly_canonical(frame_path(pattern, 123456789), ec).string();
    };
    if (has_frame_placeholder(o.in) && probe(o.in) == probe(o.out))
      throw InputError("--out names the same files as --in; refusing to overwrite the inputs");
  }
  std::optional<FrameRange> in_frames;
  if (!o.in_frames.empty()) in_frames = parse_frame_range(o.in_frames);

  const InputSequence seq = discover_sequence(o.in, in_frames);
  FrameRange outputs;
  std::int64_t strict_dropped = 0;
  if (!o.out_frames.empty()) outputs = parse_frame_range(o.out_frames);
  else outputs = default_output_frames(*filter, p, seq, &strict_dropped);
  if (outputs.size() == 0)
    throw InputError("no output frame: the input frames " + to_string(seq.range) + " at " +
                     to_string(p.in_rate) + " fps hold no output frame at " + to_string(p.out_rate) +
                     " fps" + (p.edges == EdgeMode::Strict ? " with a complete filter support" : ""));
  const std::vector<OutputPlan> plans = plan_outputs(*filter, p, seq, outputs);

  const bool show = !o.quiet;
  if (show && !filter_note.empty()) note(filter_note);
  if (show && strict_dropped > 0)
    note("--edges strict: left out " + std::to_string(strict_dropped) +
         " output frame(s) whose filter support reaches past the input frames");
  if (show && !seq.missing.empty())
    note("skipping " + std::to_string(seq.missing.size()) + " missing input frame(s), first " +
         std::to_string(seq.missing.front()) + " (--allow-missing)");

  const Device device = Device::open(o.device);
  const bool tty = show && ::isatty(STDERR_FILENO);
  WriteOptions write_options;
  write_options.png_compression = o.png_compression;
  write_options.exr_compression = o.exr_compression;
  Writer writer(o.out, write_options);
  const auto start = std::chrono::steady_clock::now();
  ResampleRun run;
  run.accum = accum;
  run.decode_threads = o.threads;
  run.files = o.in;
  run.pattern = o.in;
  run.store = [&](std::int64_t frame, Image&& image) { writer.push(frame, std::move(image)); };
  if (tty)
    run.progress = [&](std::int64_t done, std::int64_t total) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      show_progress(done, total, s);
    };
  const ResampleStats stats = resample_sequence(device, plans, run);
  writer.finish();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (tty) std::fprintf(stderr, "\n");
  if (show) {
    char buf[640];
    std::snprintf(buf, sizeof buf,
                  "resampled %lld input frames (%s at %s fps) into %lld output frames (%s at %s fps), "
                  "filter %s, edges %s, normalize %s, accum %s: %.2f s, %.2f output fps, "
                  "%.1f input fps (mixing %.2f s, waiting for decoded frames %.2f s), "
                  "at most %zu decoded frames held",
                  static_cast<long long>(stats.inputs_decoded), to_string(seq.range).c_str(),
                  to_string(p.in_rate).c_str(), static_cast<long long>(stats.outputs),
                  to_string(outputs).c_str(), to_string(p.out_rate).c_str(), filter->spec().c_str(),
                  to_string(p.edges).c_str(), to_string(p.normalize).c_str(),
                  to_string(accum).c_str(), seconds, static_cast<double>(stats.outputs) / seconds,
                  static_cast<double>(stats.inputs_decoded) / seconds, stats.mix_seconds,
                  stats.wait_seconds, stats.peak_ring_frames);
    std::cout << buf << "\noutput: " << o.out << "\n";
  }
  return 0;
}

Subcommand setup(CLI::App& root) {
  auto o = std::make_shared<Options>();
  CLI::App* app = root.add_subcommand(
      "resample", "Resample a rendered frame sequence to another frame rate with a temporal filter");
  app->add_option("--in", o->in, "Input frames, e.g. render/f.####.exr")->required();
  app->add_option("--in-rate", o->in_rate, "Input frame rate (240, 23.976, 24000/1001)")->required();
  app->add_option("--out", o->out, "Output frames, e.g. out/f.####.png")->required();
  app->add_option("--out-rate", o->out_rate, "Output frame rate")->required();
  app->add_option("--filter", o->filter, "Temporal filter, time in output frames (gaussian:sigma=0.5)")
      ->required();
  app->add_option("--edges", o->edges, "renormalize | clamp | strict (default renormalize)");
  app->add_option("--normalize", o->normalize, "sum | exact (default sum)");
  app->add_option("--accum", o->accum, "Accumulation format: fp32 fp64 fp32c fp16 snorm16 (default fp32)");
  app->add_option("--in-frames", o->in_frames, "Input frame range A-B (default: every frame on disk)");
  app->add_option("--out-frames", o->out_frames,
                  "Output frame range A-B (default: those whose centre lies within the input)");
  app->add_option("--shutter-offset", o->shutter_offset, "Shift of the filter centre, in output frames");
  app->add_flag("--allow-missing", o->allow_missing, "Skip missing input frames instead of failing");
  app->add_option("--threads", o->threads, "Decoding threads (default: from the hardware)");
  app->add_option("--png-compression", o->png_compression,
                  "zlib level of PNG outputs, 1 fastest .. 9 smallest, 0 OpenImageIO's 6 (default 2)");
  app->add_option("--exr-compression", o->exr_compression,
                  "Compression of EXR outputs: none rle zips zip piz (default zip)");
  app->add_option("--device", o->device, "OpenCL device index (see accumcl devices)");
  app->add_flag("--quiet,-q", o->quiet, "No progress, notes or summary");
  return {app, [o] { return run(*o); }};
}

}  // namespace
ACCUMCL_REGISTER_SUBCOMMAND(60, setup);
}  // namespace accumcl::cli
