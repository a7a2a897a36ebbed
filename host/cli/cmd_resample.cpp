// accumcl resample: turns an oversampled frame sequence into the final frame
// rate with a temporal filter (docs/resample.md).
#include "command.hpp"
#include "mpi_session.hpp"
#include "progress.hpp"
#include "schedule_options.hpp"

#include "accumcl/accum_buffer.hpp"
#include "accumcl/device.hpp"
#include "accumcl/error.hpp"
#include "accumcl/filter.hpp"
#include "accumcl/frame_writer.hpp"
#include "accumcl/frames.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/resample.hpp"
#include "accumcl/schedule.hpp"
#include "accumcl/work_queue.hpp"

#include <unistd.h>
#ifdef __GLIBC__
#include <malloc.h>
#endif

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <future>
#include <iostream>
#include <memory>
#include <optional>

namespace accumcl::cli {
namespace {

// The command line as given; resolve() checks it.
struct Options {
  std::string in, out, in_rate, out_rate, filter;
  std::string edges = "renormalize";
  std::string normalize = "sum";
  std::string accum = "fp32";
  std::string in_frames, out_frames;
  std::string shutter_offset = "0";
  std::string threads;  // empty: from the hardware
  std::string png_compression = "2";
  std::string exr_compression = kDefaultExrCompression;
  bool allow_missing = false;
  bool skip_existing = false;
  bool quiet = false;
  int device = -1;
};

// What the options resolve to.
struct Settings {
  std::shared_ptr<const Filter> filter;
  std::string filter_note;
  ResampleParams params;
  AccumFormat accum = AccumFormat::Fp32;
  int threads = 0;  // 0: from the hardware
  WriteOptions write;
  std::optional<FrameRange> in_frames, out_frames;
};

// The frames: what exists, which outputs are made and from what. Under MPI,
// `plans` are this rank's block of the outputs and the counts the job's.
struct Work {
  InputSequence inputs;
  FrameRange outputs;
  std::int64_t strict_dropped = 0;  // outputs --edges strict left out
  std::int64_t skipped = 0;         // outputs --skip-existing found on disk (every rank's)
  std::int64_t to_make = 0;         // outputs left to make (every rank's)
  std::vector<OutputPlan> plans;
};

// The output frames are written by a FrameWriter (accumcl/frame_writer.hpp),
// so that PNG/EXR encoding overlaps the next frame's decoding and mixing: at
// most kWriteInFlight frames waiting or being written, on the writer threads
// the hardware gives (frame_writer_threads); a failed write is rethrown by
// the first push() after it, or by finish(), and the frames queued behind it
// are not written (the outputs on disk stay the ones before the failure, in
// order).
constexpr std::size_t kWriteInFlight = 3;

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

Settings resolve(const Options& o) {
  Settings s;
  s.filter = with_option("--filter", [&] { return parse_filter(o.filter, &s.filter_note); });
  ResampleParams& p = s.params;
  p.in_rate = with_option("--in-rate", [&] { return parse_rate(o.in_rate); });
  p.out_rate = with_option("--out-rate", [&] { return parse_rate(o.out_rate); });
  p.edges = with_option("--edges", [&] { return parse_edge_mode(o.edges); });
  p.normalize = with_option("--normalize", [&] { return parse_normalize(o.normalize); });
  p.allow_missing = o.allow_missing;
  p.shutter_offset = parse_shutter_offset(o.shutter_offset);
  s.accum = with_option("--accum", [&] { return parse_accum_format(o.accum); });
  // 0: OpenImageIO's own level, 6, as before --png-level had a level 0 of its own.
  const int png = static_cast<int>(parse_integer_option("--png-compression", o.png_compression, 0, 9));
  s.write.png_level = png == 0 ? 6 : png;
  check_exr_compression(o.exr_compression);
  s.write.exr_compression = o.exr_compression;
  if (!o.threads.empty())
    s.threads = static_cast<int>(parse_integer_option("--threads", o.threads, 1, kMaxResampleThreads));
  with_option("--out", [&] { check_output_pattern(o.out); });
  {
    // The same files under another spelling (#### and %04d, ./a and a) too.
    std::error_code ec;
    const auto probe = [&](const std::string& pattern) {
      return std::filesystem::weakly_canonical(frame_path(pattern, 123456789), ec).string();
    };
    if (with_option("--in", [&] { return has_frame_placeholder(o.in); }) && probe(o.in) == probe(o.out))
      throw InputError("--out names the same files as --in; refusing to overwrite the inputs");
  }
  // Each --in-frames number is looked for on disk and each output planned:
  // both ranges are bounded before any of that.
  if (!o.in_frames.empty())
    s.in_frames = with_option("--in-frames", [&] {
      const FrameRange r = parse_frame_range(o.in_frames);
      check_frame_count(r, "input frames");
      return r;
    });
  if (!o.out_frames.empty())
    s.out_frames = with_option("--out-frames", [&] {
      const FrameRange r = parse_frame_range(o.out_frames);
      check_frame_count(r, "output frames");
      return r;
    });
  return s;
}

// Finds the input frames and plans every output frame (no decoding yet);
// keeps this rank's block of them: block r of R is the outputs
// [floor(r·n/R), floor((r+1)·n/R)) in frame order, so that each rank reads
// only the input frames its outputs use (the blocks' supports overlap by one
// filter width). One process is one block.
Work plan(const Options& o, const Settings& s, const mpi::Session& session) {
  Work w;
  const ResampleParams& p = s.params;
  w.inputs = with_option("--in", [&] { return discover_sequence(o.in, s.in_frames); });
  w.outputs = s.out_frames ? *s.out_frames : default_output_frames(*s.filter, p, w.inputs, &w.strict_dropped);
  // The default outputs of a much higher --out-rate than --in-rate.
  if (!s.out_frames) check_frame_count(w.outputs, "the default output frames");
  if (w.outputs.size() == 0)
    throw InputError("no output frame: the input frames " + to_string(w.inputs.range) + " at " +
                     to_string(p.in_rate) + " fps hold no output frame at " + to_string(p.out_rate) +
                     " fps" + (p.edges == EdgeMode::Strict ? " with a complete filter support" : ""));
  std::vector<OutputPlan> all = plan_outputs(*s.filter, p, w.inputs, w.outputs);
  const std::int64_t n = static_cast<std::int64_t>(all.size()), r = session.rank(), ranks = session.size();
  const auto first = all.begin() + n * r / ranks, last = all.begin() + n * (r + 1) / ranks;
  // Every input frame's header this block uses, before anything is written:
  // a frame of another size or channel count fails here. Each block is
  // checked against the first frame of the whole run, so that the blocks
  // agree with each other too: the first tap of the first output that has
  // one (taps increase within an output, and outputs in frame order).
  std::vector<std::int64_t> used = frames_used({first, last});
  const auto tapped = std::find_if(all.begin(), all.end(), [](const OutputPlan& q) { return !q.taps.empty(); });
  if (tapped != all.end() && (used.empty() || used.front() != tapped->taps.front().frame))
    used.insert(used.begin(), tapped->taps.front().frame);
  const ImageSpec in = check_input_headers(o.in, used);
  for (auto plan = first; plan != last; ++plan) {
    // --skip-existing: an output is done when it reads back whole at the inputs' size.
    if (o.skip_existing && in.width > 0 &&
        image_complete(frame_path(o.out, plan->frame), in.width, in.height, in.channels))
      ++w.skipped;
    else
      w.plans.push_back(std::move(*plan));
  }
  w.to_make = static_cast<std::int64_t>(w.plans.size());
  return w;
}

void print_notes(const Settings& s, const Work& w) {
  if (!s.filter_note.empty()) note(s.filter_note);
  if (w.strict_dropped > 0)
    note("--edges strict: left out " + std::to_string(w.strict_dropped) +
         " output frame(s) whose filter support reaches past the input frames");
  if (w.skipped > 0)
    note("--skip-existing: " + std::to_string(w.skipped) + " output frame(s) already present, " +
         std::to_string(w.to_make) + " to make");
  if (!w.inputs.missing.empty())
    note("skipping " + std::to_string(w.inputs.missing.size()) + " missing input frame(s), first " +
         std::to_string(w.inputs.missing.front()) + " (--allow-missing)");
}

void print_summary(const Options& o, const Settings& s, const Work& w, const ResampleStats& stats,
                   double seconds) {
  const ResampleParams& p = s.params;
  char buf[800];
  std::snprintf(buf, sizeof buf,
                "resampled %lld input frames (%s at %s fps) into %lld output frames (%s at %s fps), "
                "filter %s, edges %s, normalize %s, accum %s: %.2f s, %.2f output fps, "
                "%.1f input fps (%lld taps in %lld kernel launches; mixing %.2f s: of it %.2f s waiting for kernels, %.2f s RETURN and "
                "download; waiting for decoded frames %.2f s, for the writer %.2f s), "
                "at most %zu decoded frames held",
                static_cast<long long>(stats.inputs_decoded), to_string(w.inputs.range).c_str(),
                to_string(p.in_rate).c_str(), static_cast<long long>(stats.outputs),
                to_string(w.outputs).c_str(), to_string(p.out_rate).c_str(), s.filter->spec().c_str(),
                to_string(p.edges).c_str(), to_string(p.normalize).c_str(),
                to_string(s.accum).c_str(), seconds, static_cast<double>(stats.outputs) / seconds,
                static_cast<double>(stats.inputs_decoded) / seconds, static_cast<long long>(stats.taps),
                static_cast<long long>(stats.launches), stats.mix_seconds,
                stats.kernel_wait_seconds, stats.download_seconds, stats.wait_seconds,
                stats.store_seconds, stats.peak_ring_frames);
  std::cout << buf << mpi::ranks_text() << "\noutput: " << o.out << "\n";
}

// Opens the device on a thread of its own, so that loading the OpenCL
// platform (PoCL and LLVM) and creating the context overlap reading the
// input frames' headers; where no thread can be started, opens it at get().
class DeviceOpener {
 public:
  explicit DeviceOpener(int index) : index_(index) {
    try {
      future_ = std::async(std::launch::async, [index] { return Device::open(index); });
    } catch (const std::system_error&) {
    }
  }
  Device get() { return future_.valid() ? future_.get() : Device::open(index_); }

 private:
  int index_;
  std::future<Device> future_;  // its destructor waits for the thread
};

// The job's statistics on every rank (one process: its own): the counts
// summed (an input frame that two ranks' blocks use is decoded by both), the
// ring's peak the largest, the times rank 0's.
ResampleStats job_stats(const mpi::Session& session, ResampleStats mine) {
  mine.outputs = session.sum(mine.outputs);
  mine.inputs_decoded = session.sum(mine.inputs_decoded);
  mine.taps = session.sum(mine.taps);
  mine.launches = session.sum(mine.launches);
  mine.peak_ring_frames = static_cast<std::size_t>(session.max(static_cast<std::int64_t>(mine.peak_ring_frames)));
  return mine;
}

// Under MPI every rank runs these steps (mpi_session.hpp): a failure on any
// rank while planning, or while its block is resampled, ends every rank
// within one output frame: each rank agrees after each output it stores and,
// once its block is done, as often as the largest block has outputs.
int run(const Options& o) {
  tune_allocator();
  mpi::Session& session = mpi::Session::get();
  Settings s;
  Work w;
  std::optional<DeviceOpener> opener;
  session.step([&] {
    s = resolve(o);
    opener.emplace(o.device);
    w = plan(o, s, session);
  });
  w.skipped = session.sum(w.skipped);
  w.to_make = session.sum(w.to_make);
  const bool show = !o.quiet && g_prints_once;
  if (show) print_notes(s, w);

  if (w.to_make == 0) {
    if (show) std::cout << "every output frame is already present (--skip-existing): nothing to do\n";
    return 0;
  }
  std::optional<Device> device;
  session.step([&] { device.emplace(opener->get()); });
  const bool tty = show && ::isatty(STDERR_FILENO);
  FrameWriter writer(frame_writer_threads(0), kWriteInFlight);
  const auto start = std::chrono::steady_clock::now();
  const auto elapsed = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  const std::int64_t largest_block = session.max(static_cast<std::int64_t>(w.plans.size()));
  std::int64_t agreed = 0;
  ResampleRun run;
  run.accum = s.accum;
  run.decode_threads = s.threads;
  run.files = o.in;
  run.pattern = o.in;
  run.store = [&](std::int64_t frame, Image&& image) {
    std::vector<FrameWriter::File> files;
    files.push_back({frame_path(o.out, frame), std::move(image), s.write});
    writer.push(std::move(files));
    session.agree(nullptr);  // one process: nothing to agree on
    ++agreed;
  };
  // Under MPI the bar follows rank 0's block.
  if (tty) run.progress = [&](std::int64_t done, std::int64_t total) { show_progress(done, total, elapsed()); };
  ResampleStats stats;
  session.step([&] {
    if (w.plans.empty()) return;
    try {
      stats = resample_sequence(*device, w.plans, run);
    } catch (...) {
      // The frames finished before the failure are still written; the
      // failure is what the command reports.
      try {
        writer.finish();
      } catch (...) {
      }
      throw;
    }
  });
  for (; agreed < largest_block; ++agreed) session.agree(nullptr);
  session.step([&] { writer.finish(); });
  stats = job_stats(session, stats);
  const double seconds = elapsed();
  if (tty) std::fprintf(stderr, "\n");
  if (show) print_summary(o, s, w, stats, seconds);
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
  app->add_option("--shutter-offset", o->shutter_offset, "Shift of the filter centre, in output frames (default 0)")
      ->type_name("FLOAT");
  app->add_flag("--allow-missing", o->allow_missing, "Skip missing input frames instead of failing");
  app->add_flag("--skip-existing", o->skip_existing,
                "Leave out the output frames whose file is already there and reads back whole (resume)");
  app->add_option("--threads", o->threads,
                  "Decoding threads, 1 to " + std::to_string(kMaxResampleThreads) +
                      " (default: from the hardware, 2 to 8); at most 2 decoded frames each in memory, and up to 7 more in the mixer's batch")
      ->type_name("INT");
  app->add_option("--png-compression", o->png_compression,
                  "zlib level of PNG outputs, 1 fastest .. 9 smallest, 0 OpenImageIO's 6 (default 2)")
      ->type_name("INT");
  app->add_option("--exr-compression", o->exr_compression,
                  "Compression of EXR outputs: none rle zips zip piz (default zip)");
  add_device_option(*app, o->device);
  app->add_flag("--quiet,-q", o->quiet, "No progress, notes or summary");
  mpi::add_mpi_flag(*app);
  return {app, [o] { return mpi::run([&] { return run(*o); }); }};
}

}  // namespace
ACCUMCL_REGISTER_SUBCOMMAND(60, setup);
}  // namespace accumcl::cli
