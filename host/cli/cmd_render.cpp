// accumcl render SCENE.json --out PATTERN: renders a scene's frames through
// the emulated accumulation buffer (or T-buffer). docs/render.md.
#include "buffer_options.hpp"
#include "command.hpp"
#include "distributed.hpp"
#include "mpi_session.hpp"
#include "progress.hpp"
#include "schedule_options.hpp"

#include "accumcl/device.hpp"
#include "accumcl/error.hpp"
#include "accumcl/frame_writer.hpp"
#include "accumcl/frames.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/integrator_kind.hpp"
#include "accumcl/renderer.hpp"
#include "accumcl/scene.hpp"

#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace accumcl::cli {
namespace {

struct RenderArgs;

// A render as the command resolved it: the scene, the library's options, the
// frames and where they go.
struct RenderJob {
  Scene scene;
  RenderOptions options;
  FrameRange frames;
  std::string out;       // --out as given
  bool numbered = false;  // --out has a frame-number placeholder
  WriteOptions write;
  int write_threads = 1;
  distributed::Split split = distributed::Split::Frames;
  std::vector<std::string> notes;  // about the options, printed before the device opens

  std::string path(std::int64_t k) const { return numbered ? frame_path(out, k) : out; }
};

struct RenderArgs {
  std::string scene;
  std::string out;
  std::string frames;
  std::string transfer = "linear";
  std::string integrate = "passes";
  std::string rolling = "0";
  std::string exr_compression = kDefaultExrCompression;
  std::string png_level = std::to_string(kDefaultPngLevel);
  std::string write_threads = "0";
  bool exr_half = false;
  std::string split = "frames";
  std::string max_samples = std::to_string(kDefaultMaxSamples);
  bool fused = false;
  bool verbose = false;
  bool full = false;
  bool quiet = false;
  bool skip_existing = false;
  int device = -1;
  CLI::App* app = nullptr;
  std::unique_ptr<ScheduleArgs> schedule;
  std::unique_ptr<BufferArgs> buffer;

  bool given(const std::string& option) const { return app->count(option) > 0; }
  // Parses and checks every option and the scene; InputError naming the
  // option at fault.
  RenderJob resolve() const;

 private:
  WriteOptions resolve_write() const;
  void resolve_output(RenderJob& job) const;
  RenderOptions resolve_options(const ScheduleSetup& sched, const BufferSetup& buf) const;
};

WriteOptions RenderArgs::resolve_write() const {
  WriteOptions w;
  if (transfer == "linear") w.transfer = Transfer::Linear;
  else if (transfer == "srgb") w.transfer = Transfer::Srgb;
  else throw InputError("--transfer " + transfer + ": expected linear or srgb");
  check_exr_compression(exr_compression);
  w.exr_compression = exr_compression;
  w.png_level = static_cast<int>(parse_integer_option("--png-level", png_level, 0, 9));
  w.exr_half = exr_half;
  return w;
}

// --exr-half writes what an 8-bit colour buffer RETURNs, values k/255 that
// each read back to the same k from a half float; any other frame would be
// rounded to half's 11 bits, so it is refused.
// The extension of --out's names, lower-case.
std::string out_extension(const RenderJob& job) {
  std::string ext = std::filesystem::path(job.path(job.frames.first)).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

void check_exr_half(const RenderJob& job) {
  if (out_extension(job) != ".exr")
    throw InputError("--exr-half: --out " + job.out + " is not an EXR file (half floats are an EXR layout)");
  if (!integrator_kind_of(job.options).has_passes())
    throw InputError("--exr-half: --integrate " + integrator_kind_of(job.options).name() +
                     " computes float frames, which half floats would round; it is for --color unorm8");
  if (job.options.accum.color != ColorFormat::Unorm8)
    throw InputError("--exr-half: the colour buffer is fp32, whose frames half floats would round; it is for "
                     "--color unorm8, whose 8-bit values each read back the same");
}

void RenderArgs::resolve_output(RenderJob& job) const {
  job.frames = {job.scene.first_frame, job.scene.last_frame};
  if (!frames.empty()) job.frames = with_option("--frames", [&] { return parse_frame_range(frames); });
  // The scene's range too: its loader bounds each number (2^53), not the count.
  if (frames.empty()) check_frame_count(job.frames, scene + ": frames");
  else with_option("--frames", [&] { check_frame_count(job.frames, "frames"); });
  job.out = out;
  job.numbered = with_option("--out", [&] { return has_frame_placeholder(out); });
  if (job.frames.first != job.frames.last && !job.numbered)
    throw InputError("--out " + out + ": several frames need a frame number in the pattern "
                     "(#### or %04d)");
  with_option("--out", [&] { check_image_extension(out); });
  // An output that cannot be written fails now, not after the first frame.
  make_writable_directory(std::filesystem::path(job.path(job.frames.first)).parent_path().string(),
                          "--out " + out);
}

RenderOptions RenderArgs::resolve_options(const ScheduleSetup& sched, const BufferSetup& buf) const {
  RenderOptions o;
  o.filter = sched.filter;
  o.schedule = sched.options;
  o.integrate = with_option("--integrate", [&] { return parse_integrate(integrate); });
  // The paper's 16 samples per pixel (a kind with passes point-samples each
  // of them under --joint whatever this says).
  o.spatial_samples = given("--spatial-samples") ? sched.spatial_samples : kDefaultSpatialSamples;
  o.accum = buf.config;
  o.hardware = buf.hardware;
  o.fused = fused;
  o.cull = !full;
  // --max-samples is part of --samples auto[:TOL] (its cap).
  o.auto_samples = sched.auto_samples;
  if (o.auto_samples)
    o.auto_samples->max_samples = parse_integer_option("--max-samples", max_samples, 2, kMaxAutoSamples);
  else if (given("--max-samples"))
    throw InputError("--max-samples bounds --samples auto: give --samples auto[:TOL] or leave it out");
  // The kind's own defaults for the options not given (--samples auto's).
  integrator_kind_of(o).defaults(o, [&](const std::string& opt) { return given(opt); });
  o.rolling_shutter = parse_finite_option("--rolling-shutter", rolling);
  if (!(std::abs(o.rolling_shutter) <= kMaxRollingShutter))
    throw InputError("--rolling-shutter: '" + echo(rolling) + "' is beyond the bound of +-" +
                     std::to_string(static_cast<int>(kMaxRollingShutter)) + " frames");
  return o;
}

RenderJob RenderArgs::resolve() const {
  const ScheduleSetup sched = schedule->resolve();
  const BufferSetup buf = buffer->resolve();
  RenderJob job;
  job.write = resolve_write();
  job.scene = load_scene(scene);
  if (job.scene.world) job.notes.insert(job.notes.end(), job.scene.world->notes.begin(), job.scene.world->notes.end());
  resolve_output(job);
  job.options = resolve_options(sched, buf);
  const IntegratorKind& kind = integrator_kind_of(job.options);
  if (verbose && kind.side_images().empty())
    job.notes.push_back("--verbose: only --samples auto has more to write (the passes per tile)");
  job.split = distributed::parse_split(split);
  if (exr_half) check_exr_half(job);
  job.write_threads = frame_writer_threads(
      static_cast<int>(parse_integer_option("--write-threads", write_threads, 0, kMaxFrameWriterThreads)));
  if (given("--png-level") && out_extension(job) != ".png")
    job.notes.push_back("--png-level: --out " + out + " is not a PNG file: the level is not used");
  for (const std::string& n : kind.option_notes([&](const std::string& opt) { return given(opt); }, sched.notes))
    job.notes.push_back(n);
  return job;
}

// Where the frames go: the files (and, with --verbose, what the kind writes
// beside each), --skip-existing's test, and the progress bar.
// The frames go to `writer`, which encodes and writes them while the next
// ones render (accumcl/frame_writer.hpp).
FrameSink frame_sink(const RenderArgs& a, const RenderJob& job, const Renderer& renderer, FrameWriter& writer,
                     std::chrono::steady_clock::time_point t0) {
  FrameSink sink;
  const std::vector<std::string> sides = a.verbose ? renderer.kind().side_images() : std::vector<std::string>{};
  sink.writer = &writer;
  sink.store = [&job, &renderer, &writer, sides](std::int64_t k, Image&& img) {
    std::vector<FrameWriter::File> files;
    files.push_back({job.path(k), std::move(img), job.write});
    // What the kind writes beside the frame, taken now: it is the last frame's.
    const std::vector<Image> images = sides.empty() ? std::vector<Image>{} : renderer.integrator().side_images();
    WriteOptions side = job.write;
    side.exr_half = false;  // counts, not colours
    for (std::size_t i = 0; i < sides.size() && i < images.size(); ++i)
      files.push_back({std::filesystem::path(job.path(k)).replace_extension("." + sides[i] + ".exr").string(),
                       images[i], side});
    writer.push(std::move(files));
  };
  if (a.skip_existing) {
    const AccumConfig& c = renderer.config();
    sink.skip = [&job, &c](std::int64_t k) {
      const std::string path = job.path(k);
      if (image_complete(path, c.width, c.height, c.channels)) return true;
      std::error_code ec;
      if (std::filesystem::exists(path, ec))
        note("--skip-existing: " + path + " does not read back whole at " + std::to_string(c.width) + "x" +
             std::to_string(c.height) + "x" + std::to_string(c.channels) + ": rendering it again");
      return false;
    };
  }
  if (!a.quiet && g_prints_once && ::isatty(STDERR_FILENO)) {
    sink.progress = [t0](std::int64_t done, std::int64_t total) {
      show_progress(done, total, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      if (done == total) std::fprintf(stderr, "\n");
    };
    sink.passes = [t0](std::int64_t done, std::int64_t total, std::int64_t pass, std::int64_t passes) {
      show_progress(done, total, pass, passes,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    };
  }
  return sink;
}

// Where the time went: rendering, and writing beside it (its wait is what
// the rendering waited for the writer).
std::string time_split(const RenderStats& s, bool one_process) {
  return printf_text("time: rendering %.2f s, writing %.2f s (beside the rendering; it waited %.2f s for the writer)",
                     s.render_seconds, s.write_seconds, s.write_wait_seconds) +
         (one_process ? "" : ", summed over the ranks");
}

// The summary: the kind's notes, then its line, the time split and the output.
void print_summary(const RenderArgs& a, const RenderJob& job, const Renderer& renderer, const RenderStats& stats) {
  const SummaryParts parts = renderer.kind().summary(stats, renderer.options(), renderer.config(),
                                                     renderer.spatial_pattern().size());
  for (const std::string& n : parts.notes) note(n);
  if (a.quiet || !g_prints_once) return;
  const Scene& s = renderer.scene();
  const std::size_t spp = renderer.spatial_pattern().size();
  if (stats.skipped > 0)
    std::cout << "skipped " << stats.skipped << " frame" << plural(stats.skipped)
              << " already present (--skip-existing)\n";
  std::cout << printf_text("rendered %lld frame%s (%dx%d, ", static_cast<long long>(stats.frames),
                           plural(stats.frames), s.width, s.height)
            << parts.inside << printf_text(", %zu spatial sample%s per pixel) in %.2f s", spp,
                                           plural(static_cast<std::int64_t>(spp)), stats.seconds)
            << mpi::ranks_text() << ": " << parts.rates << "\n"
            << time_split(stats, mpi::ranks_text().empty()) << "\n";
  if (s.is_3d())
    std::cout << printf_text("triangles: %lld drawn, %lld culled, %lld outside the view, %lld degenerate "
                             "skipped (over all passes)\n",
                             static_cast<long long>(stats.triangles), static_cast<long long>(stats.culled_triangles),
                             static_cast<long long>(stats.clipped_triangles),
                             static_cast<long long>(stats.degenerate_triangles));
  std::cout
            << "output: " << (job.frames.first == job.frames.last ? job.path(job.frames.first) : job.out) << "\n";
}

int run(const RenderArgs& a) {
  RenderJob job = a.resolve();
  for (const std::string& n : job.notes) note(n);
  const Device device = Device::open(a.device);
  Renderer renderer(device, std::move(job.scene), job.options);
  if (const auto& bands = renderer.bands(); bands.size() > 1)
    note("the frame's buffers do not fit in one piece: rendering each frame in " +
         std::to_string(bands.size()) + " bands of " + std::to_string(bands.front().height) +
         " rows (the same frame bit for bit; docs/reliability.md)");
  if (const std::optional<Schedule> s = renderer.drawn_schedule(job.frames.first)) {
    for (const std::string& n : s->notes) note(n);
    if (!job.options.hardware.buffers) {
      std::vector<double> w;
      for (const Pass& p : s->passes) w.push_back(p.weight);
      for (const std::string& m : weight_warnings(renderer.config().accum, w)) warn(m);
    }
  }
  // The writer's queue: as many frames as kFrameWriterBytes holds, beside
  // the one being rendered.
  const AccumConfig& c = renderer.config();
  const std::uint64_t frame_bytes = static_cast<std::uint64_t>(c.width) * c.height * c.channels * sizeof(float);
  FrameWriter writer(job.write_threads, frame_writer_in_flight(frame_bytes, job.write_threads));
  const auto t0 = std::chrono::steady_clock::now();
  const FrameSink sink = frame_sink(a, job, renderer, writer, t0);
  const RenderStats stats = distributed::render_frames(renderer, job.frames, sink, job.split);
  print_summary(a, job, renderer, stats);
  return 0;
}

Subcommand setup(CLI::App& root) {
  auto a = std::make_shared<RenderArgs>();
  CLI::App* app = root.add_subcommand("render", "Render a scene's frames with motion blur");
  a->app = app;
  app->add_option("scene", a->scene, "Scene file (JSON; see docs/render.md)")->required()->type_name("SCENE.json");
  app->add_option("--out", a->out, "Output PATTERN: out/fence.####.exr (format by extension)")
      ->required()
      ->type_name("PATTERN");
  app->add_option("--frames", a->frames, "Frames to render, FIRST-LAST or FRAME (default: the scene's)")
      ->type_name("A-B");
  a->schedule = std::make_unique<ScheduleArgs>(*app, ScheduleArgs::Defaults{"box", 16, true, true});
  app->add_option("--max-samples", a->max_samples,
                  "With --samples auto: the most passes a tile takes (2 to 2^20); where it binds, stderr says so")
      ->type_name("N")
      ->capture_default_str();
  app->add_flag("--verbose", a->verbose,
                "With --samples auto: write each frame's passes per tile beside it (NAME.passes.exr)");
  if (CLI::Option* s = app->get_option_no_throw("--spatial-samples"))
    s->default_str(std::to_string(kDefaultSpatialSamples) + " (1 with --joint)");
  a->buffer = std::make_unique<BufferArgs>(*app);
  std::string words;
  for (const IntegratorKind* k : integrator_kinds())
    if (k != &auto_kind()) words += (words.empty() ? "" : "|") + k->name();
  app->add_option("--integrate", a->integrate,
                  "passes: emulate the hardware pass by pass; exact: the N = infinity limit, "
                  "computed per sample in double precision (docs/render.md)")
      ->type_name(words)
      ->capture_default_str();
  app->add_option("--rolling-shutter", a->rolling,
                  "Readout time D of a rolling shutter, frames: row y is exposed D((y+1/2)/H - 1/2) "
                  "frames later, top rows first (docs/render.md)")
      ->type_name("FRAMES")
      ->capture_default_str();
  app->add_flag("--fused", a->fused, "One kernel per frame, same arithmetic as the multi-pass path");
  app->add_flag("--full", a->full,
                "Rasterize every pixel and object in every pass (no tile culling, no still "
                "tiles): the same frames, for comparison");
  add_device_option(*app, a->device);
  mpi::add_mpi_flag(*app);
  app->add_option("--split", a->split,
                  "Under MPI, what the ranks share: frames (each frame on one rank) or passes "
                  "(each frame's schedule in blocks, added up on rank 0; docs/cluster.md)")
      ->type_name("frames|passes")
      ->capture_default_str();
  app->add_flag("--quiet", a->quiet, "No progress bar and no summary");
  app->add_flag("--skip-existing", a->skip_existing,
                "Leave out the frames whose file is already there and reads back whole (resume an interrupted render)");
  app->add_option("--exr-compression", a->exr_compression,
                  "Compression of EXR outputs: none rle zips zip piz (all lossless; docs/performance.md)")
      ->capture_default_str();
  app->add_flag("--exr-half", a->exr_half,
                "EXR channels as half floats, for --color unorm8: each 8-bit value reads back the same");
  app->add_option("--png-level", a->png_level, "zlib level of PNG outputs, 0 (none) to 9 (smallest); all lossless")
      ->type_name("0-9")
      ->capture_default_str();
  app->add_option("--write-threads", a->write_threads,
                  "Threads that encode frames while the next ones render (0: half the hardware's, 1 to 4)")
      ->type_name("N")
      ->capture_default_str();
  app->add_option("--transfer", a->transfer, "Transfer curve of 8-bit outputs: linear or srgb")
      ->type_name("linear|srgb")
      ->capture_default_str();
  return {app, [a] { return mpi::run([&] { return run(*a); }); }};
}

}  // namespace
ACCUMCL_REGISTER_SUBCOMMAND(40, setup);
}  // namespace accumcl::cli
