// accumcl._accumcl: the study and resample, read from the options as
// `accumcl study` and `accumcl resample` read them (host/cli/cmd_study.cpp,
// cmd_resample.cpp), in one process.
#include "common.hpp"

#include "command.hpp"
#include "schedule_options.hpp"

#include "accumcl/error.hpp"
#include "accumcl/frames.hpp"
#include "accumcl/resample.hpp"
#include "accumcl/scene.hpp"
#include "accumcl/study.hpp"

#include <filesystem>

namespace accumcl::python {
namespace {

namespace fs = std::filesystem;

// `accumcl study`'s options, as its make_plan reads them.
study::Plan study_plan(const std::string& scene_path, const py::dict& options, std::vector<std::string>& notes) {
  std::string frames, filters = "box:width=0.5,box,triangle,gaussian,mitchell,catmull-rom",
                      weightings = "weighted,importance", points = "grid,jitter,random,sobol",
                      samples = "1,2,4,8,16,32,64,128,256", hardware = "accum,tbuffer:2,tbuffer:4,tbuffer:8",
                      accum = "fp32", seeds = "3", repeats = "3", spatial = kDefaultSpatialFilter,
                      spatial_samples = "1", shutter_offset = "0", path = "fused";
  CLI::App app;
  app.add_option("--frames", frames);
  app.add_option("--filters", filters);
  app.add_option("--weightings", weightings);
  app.add_option("--points", points);
  app.add_option("--samples", samples);
  app.add_option("--hardware", hardware);
  app.add_option("--accum", accum);
  app.add_option("--seeds", seeds);
  app.add_option("--repeats", repeats);
  app.add_option("--spatial", spatial);
  app.add_option("--spatial-samples", spatial_samples);
  app.add_option("--shutter-offset", shutter_offset);
  app.add_option("--path", path);
  parse_words(app, option_words(options,
                                {"frames", "filters", "weightings", "points", "samples", "hardware", "accum",
                                 "seeds", "repeats", "spatial", "spatial_samples", "shutter_offset", "path"},
                                {}));
  using cli::parse_integer_option;
  using cli::with_option;
  study::Plan p;
  p.scene_path = scene_path;
  p.scene_name = fs::path(scene_path).stem().string();
  const Scene scene = load_scene(scene_path);
  p.frames = {scene.first_frame, scene.last_frame};
  if (!frames.empty()) p.frames = with_option("--frames", [&] { return parse_frame_range(frames); });
  p.filters.clear();
  for (const std::string& spec : study::split_filter_list(filters)) {
    std::string message;
    p.filters.push_back(with_option("--filters", [&] { return parse_filter(spec, &message); }));
    if (!message.empty()) notes.push_back(message);
  }
  p.weightings.clear();
  for (const std::string& w : study::split_list(weightings, "--weightings"))
    p.weightings.push_back(with_option("--weightings", [&] { return parse_weighting(w); }));
  p.points.clear();
  for (const std::string& s : study::split_list(points, "--points"))
    p.points.push_back(with_option("--points", [&] { return parse_points(s); }));
  p.samples.clear();
  for (const std::string& s : study::split_list(samples, "--samples"))
    p.samples.push_back(parse_integer_option("--samples", s, 1, kMaxSamples));
  p.hardware.clear();
  for (const std::string& h : study::split_list(hardware, "--hardware")) p.hardware.push_back(parse_hardware(h));
  p.accum.clear();
  for (const std::string& f : study::split_list(accum, "--accum"))
    p.accum.push_back(with_option("--accum", [&] { return parse_accum_format(f); }));
  p.seeds = static_cast<int>(parse_integer_option("--seeds", seeds, 1, 1000));
  p.repeats = static_cast<int>(parse_integer_option("--repeats", repeats, 1, 1000));
  p.spatial = with_option("--spatial", [&] { return parse_filter(spatial); });
  p.spatial_samples = static_cast<int>(parse_integer_option("--spatial-samples", spatial_samples, 1, 1 << 16));
  p.shutter_offset = cli::parse_finite_option("--shutter-offset", shutter_offset);
  if (path != "fused" && path != "multipass") throw InputError("--path " + path + ": expected fused or multipass");
  p.fused = path == "fused";
  return p;
}

py::dict run_study(const std::string& scene_path, const std::string& out, const py::dict& options,
                   const py::object& device, const py::object& progress) {
  std::vector<std::string> notes;
  const study::Plan plan = study_plan(scene_path, options, notes);
  emit_notes(notes);
  const Device d = device_of(device);
  study::Callbacks cb;
  cb.progress = [&](double done, double total) {
    check_python([&] {
      if (!progress.is_none()) progress(done, total);
    });
  };
  const study::Outcome o = without_gil([&] { return study::run_study(d, plan, out, cb); });
  std::vector<std::string> lines;
  for (const study::Row& r : o.rows) lines.push_back(study::csv_line(r));
  emit_notes([&] {
    std::vector<std::string> s;
    for (const std::string& x : o.skipped) s.push_back("no rows for " + x);
    return s;
  }());
  py::dict r;
  r["columns"] = study::csv_columns();
  r["lines"] = lines;
  r["settings"] = o.settings;
  r["reused"] = o.reused;
  r["computed"] = o.computed;
  return r;
}

// `accumcl resample`'s options (its resolve() and plan(), in one process).
struct ResampleJob {
  std::shared_ptr<const Filter> filter;
  ResampleParams params;
  AccumFormat accum = AccumFormat::Fp32;
  int threads = 0;
  WriteOptions write;
  std::vector<OutputPlan> plans;
  std::vector<std::string> notes;
};

ResampleJob resample_job(const std::string& in, const std::string& out, const py::dict& options) {
  std::string in_rate, out_rate, filter, edges = "renormalize", normalize = "sum", accum = "fp32", in_frames,
                                         out_frames, shutter_offset = "0", threads, png_compression = "2",
                                         exr_compression = "zip";
  bool allow_missing = false;
  CLI::App app;
  app.add_option("--in-rate", in_rate);
  app.add_option("--out-rate", out_rate);
  app.add_option("--filter", filter);
  app.add_option("--edges", edges);
  app.add_option("--normalize", normalize);
  app.add_option("--accum", accum);
  app.add_option("--in-frames", in_frames);
  app.add_option("--out-frames", out_frames);
  app.add_option("--shutter-offset", shutter_offset);
  app.add_option("--threads", threads);
  app.add_option("--png-compression", png_compression);
  app.add_option("--exr-compression", exr_compression);
  app.add_flag("--allow-missing", allow_missing);
  parse_words(app, option_words(options,
                                {"in_rate", "out_rate", "filter", "edges", "normalize", "accum", "in_frames",
                                 "out_frames", "shutter_offset", "threads", "png_compression", "exr_compression"},
                                {"allow_missing"}));
  using cli::parse_integer_option;
  using cli::with_option;
  ResampleJob j;
  std::string note;
  j.filter = with_option("--filter", [&] { return parse_filter(filter, &note); });
  if (!note.empty()) j.notes.push_back(note);
  ResampleParams& p = j.params;
  p.in_rate = with_option("--in-rate", [&] { return parse_rate(in_rate); });
  p.out_rate = with_option("--out-rate", [&] { return parse_rate(out_rate); });
  p.edges = with_option("--edges", [&] { return parse_edge_mode(edges); });
  p.normalize = with_option("--normalize", [&] { return parse_normalize(normalize); });
  p.allow_missing = allow_missing;
  p.shutter_offset = cli::parse_shutter_offset(shutter_offset);
  j.accum = with_option("--accum", [&] { return parse_accum_format(accum); });
  j.write.png_compression = static_cast<int>(parse_integer_option("--png-compression", png_compression, 0, 9));
  check_exr_compression(exr_compression);
  j.write.exr_compression = exr_compression;
  if (!threads.empty())
    j.threads = static_cast<int>(parse_integer_option("--threads", threads, 1, kMaxResampleThreads));
  if (!out.empty()) {
    with_option("--out", [&] {
      if (!has_frame_placeholder(out))
        throw InputError("output pattern '" + out + "' has no frame placeholder (use #### or %04d)");
      check_image_extension(out);
    });
    std::error_code ec;
    const auto probe = [&](const std::string& pattern) {
      return fs::weakly_canonical(frame_path(pattern, 123456789), ec).string();
    };
    if (with_option("--in", [&] { return has_frame_placeholder(in); }) && probe(in) == probe(out))
      throw InputError("--out names the same files as --in; refusing to overwrite the inputs");
  }
  std::optional<FrameRange> in_range, out_range;
  if (!in_frames.empty())
    in_range = with_option("--in-frames", [&] {
      const FrameRange r = parse_frame_range(in_frames);
      check_frame_count(r, "input frames");
      return r;
    });
  if (!out_frames.empty())
    out_range = with_option("--out-frames", [&] {
      const FrameRange r = parse_frame_range(out_frames);
      check_frame_count(r, "output frames");
      return r;
    });
  const InputSequence inputs = with_option("--in", [&] { return discover_sequence(in, in_range); });
  std::int64_t dropped = 0;
  const FrameRange outputs = out_range ? *out_range : default_output_frames(*j.filter, p, inputs, &dropped);
  if (!out_range) check_frame_count(outputs, "the default output frames");
  if (outputs.size() == 0)
    throw InputError("no output frame: the input frames " + to_string(inputs.range) + " at " + to_string(p.in_rate) +
                     " fps hold no output frame at " + to_string(p.out_rate) + " fps" +
                     (p.edges == EdgeMode::Strict ? " with a complete filter support" : ""));
  j.plans = plan_outputs(*j.filter, p, inputs, outputs);
  check_input_headers(in, frames_used(j.plans));
  if (dropped > 0)
    j.notes.push_back("--edges strict: left out " + std::to_string(dropped) +
                      " output frame(s) whose filter support reaches past the input frames");
  if (!inputs.missing.empty())
    j.notes.push_back("skipping " + std::to_string(inputs.missing.size()) + " missing input frame(s), first " +
                      std::to_string(inputs.missing.front()) + " (--allow-missing)");
  return j;
}

py::list run_resample(const std::string& in, const py::object& out, const py::dict& options,
                      const py::object& device, const py::object& progress) {
  const std::string out_pattern = out.is_none() ? "" : out.cast<std::string>();
  const ResampleJob job = resample_job(in, out_pattern, options);
  emit_notes(job.notes);
  const Device d = device_of(device);
  std::vector<std::pair<std::int64_t, Image>> kept;
  std::vector<std::int64_t> written;
  ResampleRun run;
  run.accum = job.accum;
  run.decode_threads = job.threads;
  run.files = in;
  run.pattern = in;
  run.store = [&](std::int64_t frame, Image&& image) {
    if (out_pattern.empty()) {
      kept.emplace_back(frame, std::move(image));
    } else {
      write_image(frame_path(out_pattern, frame), image, job.write);
      written.push_back(frame);
    }
  };
  run.progress = [&](std::int64_t done, std::int64_t total) {
    check_python([&] {
      if (!progress.is_none()) progress(done, total);
    });
  };
  without_gil([&] { resample_sequence(d, job.plans, run); });
  py::list result;
  if (out_pattern.empty())
    for (auto& [frame, image] : kept) result.append(py::make_tuple(frame, to_array(image)));
  else
    for (std::int64_t frame : written) result.append(frame);
  return result;
}

}  // namespace

void bind_batch(py::module_& m) {
  m.def("_study", &run_study, py::arg("scene_path"), py::arg("out"), py::arg("options"),
        py::arg("device") = py::none(), py::arg("progress") = py::none());
  m.def("_resample", &run_resample, py::arg("input"), py::arg("out"), py::arg("options"),
        py::arg("device") = py::none(), py::arg("progress") = py::none());
}

}  // namespace accumcl::python
