// accumcl._accumcl: scenes and the renderer, with the options of `accumcl
// render` read by the command's own option classes (docs/python.md).
#include "common.hpp"

#include "buffer_options.hpp"
#include "command.hpp"
#include "schedule_options.hpp"

#include "accumcl/error.hpp"
#include "accumcl/frames.hpp"
#include "accumcl/integrator_kind.hpp"
#include "accumcl/renderer.hpp"
#include "accumcl/scene.hpp"

#include <cmath>
#include <filesystem>
#include <memory>
#include <optional>

namespace accumcl::python {
namespace {

// A scene and where it came from: a file (study() reads it again), or text.
struct PyScene {
  Scene scene;
  std::optional<std::string> path;
  std::string name;
};

// The options of `accumcl render` that this module takes (SCENE, --out,
// --frames and the file, MPI and terminal options are the caller's).
const std::set<std::string> kRenderOptions{
    "filter",   "samples", "weighting", "points",   "seed",          "normalize", "scramble",
    "spatial",  "spatial_samples",      "shutter_offset", "color",    "accum",     "overflow",
    "channels", "hardware", "integrate", "rolling_shutter", "max_samples"};
const std::set<std::string> kRenderFlags{"joint", "fused", "full"};

struct RenderSetup {
  RenderOptions options;
  std::vector<std::string> notes;
};

// What `accumcl render` resolves from its options (RenderArgs::resolve_options
// in host/cli/cmd_render.cpp), through the same ScheduleArgs and BufferArgs.
RenderSetup resolve_render(const py::dict& kwargs) {
  CLI::App app;
  cli::ScheduleArgs sched_args(app, cli::ScheduleArgs::Defaults{"box", 16, true});
  cli::BufferArgs buffer_args(app);
  std::string integrate = "passes", rolling = "0", max_samples = std::to_string(kDefaultMaxSamples);
  bool fused = false, full = false;
  app.add_option("--integrate", integrate);
  app.add_option("--rolling-shutter", rolling);
  app.add_option("--max-samples", max_samples);
  app.add_flag("--fused", fused);
  app.add_flag("--full", full);
  parse_words(app, option_words(kwargs, kRenderOptions, kRenderFlags));
  const auto given = [&](const std::string& option) { return app.count(option) > 0; };

  const cli::ScheduleSetup sched = sched_args.resolve();
  const cli::BufferSetup buf = buffer_args.resolve();
  RenderSetup r;
  RenderOptions& o = r.options;
  o.filter = sched.filter;
  o.schedule = sched.options;
  o.integrate = cli::with_option("--integrate", [&] { return parse_integrate(integrate); });
  o.spatial_samples = given("--spatial-samples") ? sched.spatial_samples : kDefaultSpatialSamples;
  o.accum = buf.config;
  o.hardware = buf.hardware;
  o.fused = fused;
  o.cull = !full;
  o.auto_samples = sched.auto_samples;
  if (o.auto_samples)
    o.auto_samples->max_samples = cli::parse_integer_option("--max-samples", max_samples, 2, kMaxAutoSamples);
  else if (given("--max-samples"))
    throw InputError("--max-samples bounds --samples auto: give --samples auto[:TOL] or leave it out");
  integrator_kind_of(o).defaults(o, given);
  o.rolling_shutter = cli::parse_finite_option("--rolling-shutter", rolling);
  if (!(std::abs(o.rolling_shutter) <= kMaxRollingShutter))
    throw InputError("--rolling-shutter: '" + echo(rolling) + "' is beyond the bound of +-" +
                     std::to_string(static_cast<int>(kMaxRollingShutter)) + " frames");
  r.notes = integrator_kind_of(o).option_notes(given, sched.notes);
  return r;
}

// The renderer keeps a reference to its device: both on the heap, where
// neither moves.
struct PyRenderer {
  std::shared_ptr<Device> device;
  std::unique_ptr<Renderer> renderer;
  std::vector<std::string> notes;
};

py::array_t<Pass> passes_array(const Schedule& s) {
  return py::array_t<Pass>(static_cast<py::ssize_t>(s.passes.size()), s.passes.data());
}

py::array_t<float> render_frame(PyRenderer& r, const py::object& frame, const py::object& progress) {
  const std::int64_t k =
      cli::parse_integer_option("frame", word(frame), -kMaxFrameNumber, kMaxFrameNumber);
  const std::optional<Schedule> s = r.renderer->drawn_schedule(k);
  const std::int64_t n = s ? static_cast<std::int64_t>(s->passes.size()) : 0;
  if (!progress.is_none()) progress(0, n);
  // Ctrl-C and the callback between the chunks of a long frame's passes.
  r.renderer->set_pass_progress([&](std::int64_t done, std::int64_t total) {
    check_python([&] {
      if (!progress.is_none()) progress(done, total);
    });
  });
  struct Unset {
    Renderer& r;
    ~Unset() { r.set_pass_progress({}); }
  } unset{*r.renderer};
  Image image = without_gil([&] { return r.renderer->render(k); });
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  if (!progress.is_none()) progress(n, n);
  return to_array(image);
}

void bind_scene(py::module_& m) {
  py::class_<PyScene>(m, "Scene", py::dynamic_attr(),
                      "A scene as `accumcl render` reads it (docs/render.md, 'Scenes'): Scene.load(path), "
                      "Scene.from_dict(d) or Scene.from_json(text).")
      .def_static(
          "load",
          [](const std::string& path) {
            PyScene s{without_gil([&] { return load_scene(path); }), path, ""};
            s.name = std::filesystem::path(path).stem().string();
            return s;
          },
          py::arg("path"),
          "Loads a scene file; image paths are relative to its folder. InputError naming the file and the JSON "
          "path of the first problem ('scene.json: objects[2].motion.velocity: expected an array of 2 numbers').")
      .def_static(
          "from_json",
          [](const std::string& text, const std::string& base_dir, const std::string& name) {
            return PyScene{parse_scene(text, base_dir, name), std::nullopt, name};
          },
          py::arg("text"), py::arg("base_dir") = ".", py::arg("name") = "scene",
          "A scene from JSON text; base_dir resolves image paths, name starts the error messages.")
      .def_static(
          "from_dict",
          [](const py::dict& d, const std::string& base_dir, const std::string& name) {
            const std::string text = py::module_::import("json").attr("dumps")(d, py::arg("allow_nan") = false)
                                         .cast<std::string>();
            return PyScene{parse_scene(text, base_dir, name), std::nullopt, name};
          },
          py::arg("d"), py::arg("base_dir") = ".", py::arg("name") = "scene",
          "A scene from a dict shaped as the JSON file (the keys and values of docs/render.md).")
      .def_property_readonly("width", [](const PyScene& s) { return s.scene.width; })
      .def_property_readonly("height", [](const PyScene& s) { return s.scene.height; })
      .def_property_readonly("channels", [](const PyScene& s) { return s.scene.channels; },
                             "1 for a grey scene, else 3: the channels of its frames.")
      .def_property_readonly("frames", [](const PyScene& s) {
        return py::make_tuple(s.scene.first_frame, s.scene.last_frame);
      }, "The scene's output frames (first, last), inclusive.")
      .def_property_readonly("background", [](const PyScene& s) { return s.scene.background; })
      .def_property_readonly("object_count", [](const PyScene& s) { return s.scene.objects.size(); })
      .def_property_readonly("is_3d", [](const PyScene& s) { return s.scene.is_3d(); })
      .def_property_readonly("path", [](const PyScene& s) -> py::object {
        return s.path ? py::cast(*s.path) : py::none();
      }, "The file it was loaded from; None for one made from a dict or text.")
      .def_property_readonly("name", [](const PyScene& s) { return s.name; })
      .def("__repr__", [](const PyScene& s) {
        return "<accumcl.Scene " + s.name + ": " + std::to_string(s.scene.width) + "x" +
               std::to_string(s.scene.height) + ", frames " + std::to_string(s.scene.first_frame) + "-" +
               std::to_string(s.scene.last_frame) + ">";
      });
}

void bind_renderer(py::module_& m) {
  py::class_<PyRenderer>(m, "_Renderer")
      .def(py::init([](const PyScene& scene, const py::dict& options, const py::object& device) {
             RenderSetup setup = resolve_render(options);
             auto owner = std::make_unique<PyRenderer>();
             PyRenderer& r = *owner;
             r.device = std::make_shared<Device>(device_of(device));
             r.notes = std::move(setup.notes);
             Scene copy = scene.scene;
             r.renderer = without_gil(
                 [&] { return std::make_unique<Renderer>(*r.device, std::move(copy), setup.options); });
             if (const std::optional<Schedule> s = r.renderer->drawn_schedule(scene.scene.first_frame)) {
               r.notes.insert(r.notes.end(), s->notes.begin(), s->notes.end());
               if (!setup.options.hardware.buffers) {
                 std::vector<double> w;
                 for (const Pass& p : s->passes) w.push_back(p.weight);
                 for (const std::string& x : cli::weight_warnings(r.renderer->config().accum, w))
                   r.notes.push_back(x);
               }
             }
             emit_notes(r.notes);
             return owner;
           }),
           py::arg("scene"), py::arg("options"), py::arg("device") = py::none())
      .def("render", &render_frame, py::arg("frame") = 0, py::arg("progress") = py::none())
      .def("schedule", [](const PyRenderer& r, const py::object& frame) -> py::object {
        const std::int64_t k = cli::parse_integer_option("frame", word(frame), -kMaxFrameNumber, kMaxFrameNumber);
        const std::optional<Schedule> s = r.renderer->drawn_schedule(k);
        return s ? py::object(passes_array(*s)) : py::none();
      }, py::arg("frame") = 0)
      .def_property_readonly("width", [](const PyRenderer& r) { return r.renderer->config().width; })
      .def_property_readonly("height", [](const PyRenderer& r) { return r.renderer->config().height; })
      .def_property_readonly("channels", [](const PyRenderer& r) { return r.renderer->config().channels; })
      .def_property_readonly("kind", [](const PyRenderer& r) { return r.renderer->kind().name(); })
      .def_property_readonly("spatial_samples", [](const PyRenderer& r) {
        return r.renderer->spatial_pattern().size();
      })
      .def_property_readonly("last_passes", [](const PyRenderer& r) { return r.renderer->last_passes(); })
      .def_property_readonly("notes", [](const PyRenderer& r) { return r.notes; })
      .def_property_readonly("device", [](const PyRenderer& r) { return *r.device; });

  m.def(
      "_frame_range",
      [](const py::object& frames, const PyScene& scene) {
        FrameRange r{scene.scene.first_frame, scene.scene.last_frame};
        if (frames.is_none()) {
          check_frame_count(r, scene.name + ": frames");
        } else {
          r = cli::with_option("--frames", [&] { return parse_frame_range(word(frames)); });
          cli::with_option("--frames", [&] { check_frame_count(r, "frames"); });
        }
        return py::make_tuple(r.first, r.last);
      },
      py::arg("frames"), py::arg("scene"));
}

}  // namespace

void bind_render(py::module_& m) {
  bind_scene(m);
  bind_renderer(m);
}

}  // namespace accumcl::python
