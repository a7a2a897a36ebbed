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
#include "accumcl/image_io.hpp"
#include "accumcl/renderer.hpp"
#include "accumcl/scene.hpp"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

namespace accumcl::cli {
namespace {

struct RenderArgs {
  std::string scene;
  std::string out;
  std::string frames;
  std::string transfer = "linear";
  std::string integrate = "passes";
  std::string rolling = "0";
  std::string exr_compression = "zip";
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
};

int run(const RenderArgs& a) {
  ScheduleSetup sched = a.schedule->resolve();
  const BufferSetup buf = a.buffer->resolve();
  Transfer transfer;
  if (a.transfer == "linear") transfer = Transfer::Linear;
  else if (a.transfer == "srgb") transfer = Transfer::Srgb;
  else throw InputError("--transfer " + a.transfer + ": expected linear or srgb");
  check_exr_compression(a.exr_compression);

  Scene scene = load_scene(a.scene);
  std::int64_t first = scene.first_frame, last = scene.last_frame;
  if (!a.frames.empty()) {
    const FrameRange r = with_option("--frames", [&] { return parse_frame_range(a.frames); });
    first = r.first;
    last = r.last;
  }
  // The scene's range too: its loader bounds each number (2^53), not the count.
  if (a.frames.empty()) check_frame_count({first, last}, a.scene + ": frames");
  else with_option("--frames", [&] { check_frame_count({first, last}, "frames"); });
  const bool numbered = with_option("--out", [&] { return has_frame_placeholder(a.out); });
  if (first != last && !numbered)
    throw InputError("--out " + a.out + ": several frames need a frame number in the pattern "
                     "(#### or %04d)");
  auto out_path = [&](std::int64_t k) { return numbered ? frame_path(a.out, k) : a.out; };
  with_option("--out", [&] { check_image_extension(a.out); });
  // An output that cannot be written fails now, not after the first frame.
  make_writable_directory(std::filesystem::path(out_path(first)).parent_path().string(),
                          "--out " + a.out);

  RenderOptions o;
  o.filter = sched.filter;
  o.schedule = sched.options;
  o.spatial = sched.options.spatial;
  o.integrate = with_option("--integrate", [&] { return parse_integrate(a.integrate); });
  const bool exact = o.integrate == Integrate::Exact;
  // The rasterizer's default is the paper's 16 samples per pixel (1 when
  // --joint point-samples each pass; exact integration has no passes).
  o.spatial_samples = a.app->count("--spatial-samples")
                          ? sched.spatial_samples
                          : (o.schedule.joint && !exact ? 1 : kDefaultSpatialSamples);
  o.accum = buf.config;
  o.hardware = buf.hardware;
  o.fused = a.fused;
  o.cull = !a.full;
  if (sched.auto_samples) {
    // A speed mode with its own defaults: nested Sobol' points, equal
    // weights, fp64 sums of an fp32 colour buffer (docs/render.md).
    if (exact) throw InputError("--integrate exact has no passes for --samples auto to choose: leave out one of them");
    o.auto_samples = sched.auto_samples;
    o.auto_samples->max_samples = parse_integer_option("--max-samples", a.max_samples, 2, kMaxAutoSamples);
    if (!a.app->count("--points")) o.schedule.points = PointSet::Sobol;
    if (!a.app->count("--weighting")) o.schedule.weighting = Weighting::Importance;
    if (!a.app->count("--accum")) o.accum.accum = AccumFormat::Fp64;
  } else if (a.app->count("--max-samples")) {
    throw InputError("--max-samples bounds --samples auto: give --samples auto[:TOL] or leave it out");
  }
  if (a.verbose && !sched.auto_samples)
    note("--verbose: only --samples auto has more to write (the passes per tile)");
  o.rolling_shutter = parse_finite_option("--rolling-shutter", a.rolling);
  if (!(std::abs(o.rolling_shutter) <= kMaxRollingShutter))
    throw InputError("--rolling-shutter: '" + echo(a.rolling) + "' is beyond the bound of +-" +
                     std::to_string(static_cast<int>(kMaxRollingShutter)) + " frames");
  const distributed::Split split = distributed::parse_split(a.split);
  if (exact) {
    // Exact integration has no schedule and no buffer: say which options it ignores.
    std::string ignored;
    for (const char* opt : {"--samples", "--weighting", "--points", "--seed", "--normalize",
                            "--scramble", "--joint", "--accum", "--color", "--overflow"})
      if (a.app->count(opt)) ignored += std::string(ignored.empty() ? "" : ", ") + opt;
    if (!ignored.empty())
      note("--integrate exact computes the N = infinity limit in double precision: it ignores " +
           ignored);
  } else {
    for (const std::string& n : sched.notes) note(n);
  }
  const Device device = Device::open(a.device);
  Renderer renderer(device, std::move(scene), o);
  if (const auto& tiles = renderer.tiles(); tiles.size() > 1)
    note("the frame's buffers do not fit in one piece: rendering each frame in " +
         std::to_string(tiles.size()) + " tiles of " + std::to_string(tiles.front().height) +
         " rows (the same frame bit for bit; docs/reliability.md)");
  if (!exact) {
    const Schedule s = renderer.schedule(first);
    for (const std::string& n : s.notes) note(n);
    if (!o.hardware.buffers) {
      std::vector<double> w;
      for (const Pass& p : s.passes) w.push_back(p.weight);
      for (const std::string& m : weight_warnings(renderer.config().accum, w)) warn(m);
    }
  }

  const bool show = !a.quiet && g_prints_once && ::isatty(STDERR_FILENO);
  const auto t0 = std::chrono::steady_clock::now();
  WriteOptions wo;
  wo.transfer = transfer;
  wo.exr_compression = a.exr_compression;
  FrameSink sink;
  const AdaptiveIntegrator* adaptive = renderer.adaptive();
  sink.store = [&](std::int64_t k, Image&& img) {
    write_image(out_path(k), img, wo);
    // Beside the frame: its passes per tile, one float channel.
    if (a.verbose && adaptive)
      write_image(std::filesystem::path(out_path(k)).replace_extension(".passes.exr").string(),
                  adaptive->tile_pass_image(), wo);
  };
  if (a.skip_existing) {
    const AccumConfig& c = renderer.config();
    sink.skip = [&](std::int64_t k) {
      const std::string path = out_path(k);
      if (image_complete(path, c.width, c.height, c.channels)) return true;
      std::error_code ec;
      if (std::filesystem::exists(path, ec))
        note("--skip-existing: " + path + " does not read back whole at " + std::to_string(c.width) + "x" +
             std::to_string(c.height) + "x" + std::to_string(c.channels) + ": rendering it again");
      return false;
    };
  }
  if (show)
    sink.progress = [&](std::int64_t done, std::int64_t total) {
      show_progress(done, total,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      if (done == total) std::fprintf(stderr, "\n");
    };
  if (show)
    sink.passes = [&](std::int64_t done, std::int64_t total, std::int64_t pass, std::int64_t passes) {
      show_progress(done, total, pass, passes,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    };
  const RenderStats stats = distributed::render_frames(renderer, {first, last}, sink, split);
  const std::int64_t total = stats.frames, passes = stats.passes;
  const double sec = stats.seconds;
  if (o.auto_samples && stats.tiles.capped_tiles > 0) {
    const double tiles = double(stats.tiles.tiles) * double(std::max<std::int64_t>(total, 1));
    const double pixels = double(renderer.scene().width) * renderer.scene().height * double(std::max<std::int64_t>(total, 1));
    char cap[512];
    std::snprintf(cap, sizeof cap,
                  "--max-samples %lld binds in %lld of %lld frame%s: %lld tile%s (%.3g%% of the tiles, "
                  "%lld pixels, %.3g%% of the pixels) stopped with an estimated error above %.3g, "
                  "within x %lld-%lld, y %lld-%lld (--verbose: the passes per tile beside each frame)",
                  static_cast<long long>(o.auto_samples->max_samples),
                  static_cast<long long>(stats.tiles.capped_frames), static_cast<long long>(total),
                  total == 1 ? "" : "s", static_cast<long long>(stats.tiles.capped_tiles),
                  stats.tiles.capped_tiles == 1 ? "" : "s", 100.0 * double(stats.tiles.capped_tiles) / tiles,
                  static_cast<long long>(stats.tiles.capped_pixels), 100.0 * double(stats.tiles.capped_pixels) / pixels,
                  o.auto_samples->tolerance, static_cast<long long>(stats.tiles.capped.x0),
                  static_cast<long long>(stats.tiles.capped.x1 - 1), static_cast<long long>(stats.tiles.capped.y0),
                  static_cast<long long>(stats.tiles.capped.y1 - 1));
    note(cap);
  }
  if (!a.quiet && g_prints_once) {
    const Scene& s = renderer.scene();
    const std::string ranks = mpi::ranks_text();
    const double pixel_passes = double(s.width) * s.height * double(passes);
    const auto spp = renderer.spatial_pattern().size();
    char line[512];
    if (o.auto_samples)
      std::snprintf(line, sizeof line,
                    "rendered %lld frame%s (%dx%d, --samples auto:%.3g, passes per tile %lld min, %.1f "
                    "mean, %lld max over %lld tiles, %zu spatial sample%s per pixel) in %.2f s%s: "
                    "rasterized %.3g samples per frame (%.3g%% of --samples %lld)\n",
                    static_cast<long long>(total), total == 1 ? "" : "s", s.width, s.height,
                    o.auto_samples->tolerance, static_cast<long long>(stats.tiles.min),
                    stats.tiles.mean, static_cast<long long>(stats.tiles.max),
                    static_cast<long long>(stats.tiles.tiles), spp, spp == 1 ? "" : "s", sec, ranks.c_str(),
                    double(stats.pixel_passes) * double(spp) / double(std::max<std::int64_t>(total, 1)),
                    100.0 * double(stats.pixel_passes) /
                        std::max(double(s.width) * s.height * double(o.auto_samples->max_samples) * double(total), 1.0),
                    static_cast<long long>(o.auto_samples->max_samples));
    else if (exact)
      std::snprintf(line, sizeof line,
                    "rendered %lld frame%s (%dx%d, exact, %.1f events per sample on average, %lld "
                    "at most, %zu spatial sample%s per pixel) in %.2f s%s: %.3g samples/s\n",
                    static_cast<long long>(total), total == 1 ? "" : "s", s.width, s.height,
                    stats.mean_events(), static_cast<long long>(stats.max_events), spp,
                    spp == 1 ? "" : "s", sec, ranks.c_str(),
                    double(s.width) * s.height * double(spp) * double(total) / std::max(sec, 1e-9));
    else
    // Rates count every pixel of every pass (what the frames amount to);
    // the share rasterized is what culling left to draw.
    std::snprintf(line, sizeof line,
                  "rendered %lld frame%s (%dx%d, %lld passes, %zu spatial sample%s per pixel) in "
                  "%.2f s%s: %.3g pixel-passes/s, %.3g samples/s; rasterized %.3g samples per "
                  "frame (%.3g%% of all)\n",
                  static_cast<long long>(total), total == 1 ? "" : "s", s.width, s.height,
                  static_cast<long long>(passes), spp, spp == 1 ? "" : "s", sec, ranks.c_str(),
                  pixel_passes / std::max(sec, 1e-9),
                  pixel_passes * double(spp) / std::max(sec, 1e-9),
                  double(stats.pixel_passes) * double(spp) / double(std::max<std::int64_t>(total, 1)),
                  100.0 * double(stats.pixel_passes) / std::max(pixel_passes, 1.0));
    if (stats.skipped > 0)
      std::cout << "skipped " << stats.skipped << " frame" << (stats.skipped == 1 ? "" : "s")
                << " already present (--skip-existing)\n";
    std::cout << line << "output: " << (first == last ? out_path(first) : a.out) << "\n";
  }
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
  a->schedule = std::make_unique<ScheduleArgs>(*app, ScheduleArgs::Defaults{"box", 16, true});
  app->add_option("--max-samples", a->max_samples,
                  "With --samples auto: the most passes a tile takes (2 to 2^20); where it binds, stderr says so")
      ->type_name("N")
      ->capture_default_str();
  app->add_flag("--verbose", a->verbose,
                "With --samples auto: write each frame's passes per tile beside it (NAME.passes.exr)");
  if (CLI::Option* s = app->get_option_no_throw("--spatial-samples"))
    s->default_str(std::to_string(kDefaultSpatialSamples) + " (1 with --joint)");
  a->buffer = std::make_unique<BufferArgs>(*app);
  app->add_option("--integrate", a->integrate,
                  "passes: emulate the hardware pass by pass; exact: the N = infinity limit, "
                  "computed per sample in double precision (docs/render.md)")
      ->type_name("passes|exact")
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
                  "Compression of EXR outputs: none rle zips zip piz (all lossless)")
      ->capture_default_str();
  app->add_option("--transfer", a->transfer, "Transfer curve of 8-bit outputs: linear or srgb")
      ->type_name("linear|srgb")
      ->capture_default_str();
  return {app, [a] { return mpi::run([&] { return run(*a); }); }};
}

}  // namespace
ACCUMCL_REGISTER_SUBCOMMAND(40, setup);
}  // namespace accumcl::cli
