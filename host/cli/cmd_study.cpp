// accumcl study SCENE.json --out DIR: the speed-accuracy study (docs/study.md).
// Sweeps render settings against the exact (or high-N) reference, writes
// DIR/results.csv and DIR/summary.csv, and draws the plots and DIR/report.md
// with examples/plot_study.py.
#include "command.hpp"
#include "mpi_session.hpp"
#include "progress.hpp"
#include "schedule_options.hpp"
#include "share_script.hpp"

#include "accumcl/device.hpp"
#include "accumcl/error.hpp"
#include "accumcl/frames.hpp"
#include "accumcl/study.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

namespace accumcl::cli {
namespace {

namespace fs = std::filesystem;

struct StudyArgs {
  std::string scene, out, frames;
  std::string filters = "box:width=0.5,box,triangle,gaussian,mitchell,catmull-rom";
  std::string weightings = "weighted,importance";
  std::string points = "grid,jitter,random,sobol";
  std::string samples = "1,2,4,8,16,32,64,128,256";
  std::string hardware = "accum,tbuffer:2,tbuffer:4,tbuffer:8";
  std::string accum = "fp32";
  std::string seeds = "3", repeats = "3";
  std::string spatial = kDefaultSpatialFilter, spatial_samples = "1", shutter_offset = "0";
  std::string path = "fused";
  int device = -1;
  bool quiet = false, no_plots = false;
};

study::Plan make_plan(const StudyArgs& a) {
  study::Plan p;
  p.scene_path = a.scene;
  p.scene_name = fs::path(a.scene).stem().string();
  const Scene scene = load_scene(a.scene);
  p.frames = {scene.first_frame, scene.last_frame};
  if (!a.frames.empty()) p.frames = with_option("--frames", [&] { return parse_frame_range(a.frames); });
  p.filters.clear();
  for (const std::string& spec : study::split_filter_list(a.filters)) {
    std::string message;
    p.filters.push_back(with_option("--filters", [&] { return parse_filter(spec, &message); }));
    if (!message.empty()) note(message);
  }
  p.weightings.clear();
  for (const std::string& w : study::split_list(a.weightings, "--weightings"))
    p.weightings.push_back(with_option("--weightings", [&] { return parse_weighting(w); }));
  p.points.clear();
  for (const std::string& s : study::split_list(a.points, "--points"))
    p.points.push_back(with_option("--points", [&] { return parse_points(s); }));
  p.samples.clear();
  for (const std::string& s : study::split_list(a.samples, "--samples"))
    p.samples.push_back(parse_integer_option("--samples", s, 1, kMaxSamples));
  p.hardware.clear();
  for (const std::string& h : study::split_list(a.hardware, "--hardware"))
    p.hardware.push_back(parse_hardware(h));
  p.accum.clear();
  for (const std::string& f : study::split_list(a.accum, "--accum"))
    p.accum.push_back(with_option("--accum", [&] { return parse_accum_format(f); }));
  p.seeds = static_cast<int>(parse_integer_option("--seeds", a.seeds, 1, 1000));
  p.repeats = static_cast<int>(parse_integer_option("--repeats", a.repeats, 1, 1000));
  p.spatial = with_option("--spatial", [&] { return parse_filter(a.spatial); });
  p.spatial_samples = static_cast<int>(parse_integer_option("--spatial-samples", a.spatial_samples, 1, 1 << 16));
  p.shutter_offset = parse_finite_option("--shutter-offset", a.shutter_offset);
  if (a.path != "fused" && a.path != "multipass")
    throw InputError("--path " + a.path + ": expected fused or multipass");
  p.fused = a.path == "fused";
  return p;
}

int run(const StudyArgs& a) {
  const study::Plan plan = make_plan(a);
  const Device device = Device::open(a.device);
  // Under MPI only rank 0 shows progress and information (g_prints_once).
  const bool show = !a.quiet && g_prints_once && ::isatty(STDERR_FILENO);
  const auto t0 = std::chrono::steady_clock::now();
  study::Callbacks cb;
  mpi::Session& session = mpi::Session::get();
  if (session.active()) {
    cb.ranks.rank = session.rank();
    cb.ranks.size = session.size();
    cb.ranks.step = [&session](const std::function<void()>& f) { session.step(f); };
    cb.ranks.gather = [&session](const std::string& mine) {
      std::vector<std::string> all;
      for (const auto& bytes : session.gather(std::vector<std::uint8_t>(mine.begin(), mine.end())))
        all.emplace_back(bytes.begin(), bytes.end());
      return all;
    };
  }
  if (!a.quiet && g_prints_once) cb.info = [&](const std::string& s) {
    if (show) std::fprintf(stderr, "\r\033[K");
    std::cout << s << std::endl;
  };
  if (show)
    cb.progress = [&](double done, double total) {
      show_progress(done, total,
                    std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(),
                    "of the passes");
    };
  const study::Outcome o = study::run_study(device, plan, a.out, cb);
  if (show) std::fprintf(stderr, "\n");
  for (const std::string& s : o.skipped) note("no rows for " + s);
  const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!g_prints_once) return 0;  // rank 0 reports and draws the plots
  if (!a.quiet)
    std::cout << "study of " << plan.scene_name << ": " << o.settings << " settings, "
              << o.rows.size() << " runs (" << o.reused << " from an earlier study, " << o.computed
              << " run now) in " << seconds_text(sec) << mpi::ranks_text() << "\n"
              << "wrote " << (fs::path(a.out) / "results.csv").string() << " and "
              << (fs::path(a.out) / "summary.csv").string() << "\n";
  if (!a.no_plots) {
    // The script ends with this process (an interrupt ends it at once) and
    // runs inside the outcome's lock on the folder.
    run_python(share_script("plot_study.py"), {a.out, "--die-with", std::to_string(::getpid())},
               "drawing the study's plots");
    if (!a.quiet)
      std::cout << "wrote " << (fs::path(a.out) / "report.md").string() << " and the plots\n";
  }
  return 0;
}

Subcommand setup(CLI::App& root) {
  auto a = std::make_shared<StudyArgs>();
  CLI::App* app = root.add_subcommand(
      "study", "Measure error against the exact reference and time per frame over a sweep of settings");
  app->add_option("scene", a->scene, "Scene file (JSON; see docs/render.md)")->required()->type_name("SCENE.json");
  app->add_option("--out", a->out, "Folder for results.csv, summary.csv, the plots and report.md")
      ->required()
      ->type_name("DIR");
  app->add_option("--frames", a->frames, "Frames, FIRST-LAST or FRAME (default: the scene's)")->type_name("A-B");
  app->add_option("--filters", a->filters, "Temporal filters, comma-separated specs (key=value continues the previous one)")
      ->type_name("LIST")->capture_default_str();
  app->add_option("--weightings", a->weightings, "weighted, importance")->type_name("LIST")->capture_default_str();
  app->add_option("--points", a->points, "grid, jitter, random, sobol")->type_name("LIST")->capture_default_str();
  app->add_option("--samples", a->samples, "Passes per frame N")->type_name("LIST")->capture_default_str();
  app->add_option("--hardware", a->hardware, "accum, tbuffer:2, tbuffer:4, tbuffer:8 (T-buffer rows: N = M, importance)")
      ->type_name("LIST")->capture_default_str();
  app->add_option("--accum", a->accum, "Accumulation formats: fp32, fp64, fp32c, fp16, snorm16")
      ->type_name("LIST")->capture_default_str();
  app->add_option("--seeds", a->seeds, "Seeds per setting for jitter, random and sobol")->type_name("K")->capture_default_str();
  app->add_option("--repeats", a->repeats, "Timing repeats per run (the median is reported)")->type_name("R")->capture_default_str();
  app->add_option("--spatial", a->spatial, "Spatial filter, radius in pixels")->type_name("SPEC")->capture_default_str();
  app->add_option("--spatial-samples", a->spatial_samples,
                  "Spatial samples per pixel (the same pattern in the reference and every run)")
      ->type_name("S")->capture_default_str();
  app->add_option("--shutter-offset", a->shutter_offset, "Frames added to every sample time")->type_name("FRAMES")->capture_default_str();
  app->add_option("--path", a->path, "fused or multipass: the pass path that is timed")->type_name("P")->capture_default_str();
  add_device_option(*app, a->device);
  mpi::add_mpi_flag(*app);
  app->add_flag("--no-plots", a->no_plots, "Write the CSVs only (no matplotlib needed)");
  app->add_flag("--quiet", a->quiet, "No progress bar and no summary");
  return {app, [a] { return mpi::run([&] { return run(*a); }); }};
}

}  // namespace
ACCUMCL_REGISTER_SUBCOMMAND(45, setup);
}  // namespace accumcl::cli
