// accumcl._accumcl: errors, devices, images, filters and schedules.
#include "common.hpp"

#include "buffer_options.hpp"
#include "command.hpp"
#include "schedule_options.hpp"

#include "accumcl/count.hpp"
#include "accumcl/error.hpp"
#include "accumcl/filter.hpp"
#include "accumcl/frames.hpp"
#include "accumcl/schedule.hpp"

#include <pybind11/complex.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <mutex>

namespace accumcl::python {

py::handle g_note_category;  // owned by the module (its attribute Note)

namespace {

std::string first_line(const std::string& s) { return s.substr(0, s.find('\n')); }

// The filter a Python Filter holds.
struct PyFilter {
  std::shared_ptr<const Filter> filter;
};

}  // namespace

Device device_of(const py::handle& device) {
  // Never destroyed: PoCL may still hold threads when the interpreter ends.
  static auto* opened = new std::map<int, Device>;
  static auto* mutex = new std::mutex;
  if (py::isinstance<Device>(device)) return device.cast<Device>();
  int index = -1;
  if (!device.is_none()) {
    if (!py::isinstance<py::int_>(device) || py::isinstance<py::bool_>(device))
      throw py::type_error("device: expected None, a device index or an accumcl.Device");
    const std::string text = py::str(device);
    index = static_cast<int>(parse_count("device", text, 0, 2147483647, "a device index"));
  }
  // The lock is taken without the GIL: a thread that waits for it holding
  // the GIL would stop the one opening the device from taking the GIL back.
  return without_gil([&] {
    std::lock_guard<std::mutex> lock(*mutex);
    if (const auto it = opened->find(index); it != opened->end()) return it->second;
    Device d = Device::open(index);
    opened->emplace(index, d);
    return d;
  });
}

py::array_t<float> to_array(const Image& image) {
  py::array_t<float> a({static_cast<py::ssize_t>(image.height), static_cast<py::ssize_t>(image.width),
                        static_cast<py::ssize_t>(image.channels)});
  std::memcpy(a.mutable_data(), image.pixels.data(), image.pixels.size() * sizeof(float));
  return a;
}

Image from_array(const py::handle& array, const std::string& what, int width, int height, int channels) {
  using Floats = py::array_t<float, py::array::c_style | py::array::forcecast>;
  Floats a = Floats::ensure(array);
  if (!a) {
    PyErr_Clear();
    throw InputError(what + ": expected an array of numbers (height, width, channels)");
  }
  const auto shape_text = [&] {
    std::string s = "(";
    for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
    return s + (a.ndim() == 1 ? ",)" : ")");
  };
  if (a.ndim() != 2 && a.ndim() != 3)
    throw InputError(what + ": expected an array of shape (height, width, channels) or (height, width), got shape " +
                     shape_text());
  const py::ssize_t h = a.shape(0), w = a.shape(1), c = a.ndim() == 3 ? a.shape(2) : 1;
  if (h < 1 || w < 1 || c < 1 || h > 1 << 30 || w > 1 << 30 || c > 1 << 30)
    throw InputError(what + ": shape " + shape_text() + " holds no image");
  if ((width >= 0 && w != width) || (height >= 0 && h != height) || (channels >= 0 && c != channels))
    throw InputError(what + ": shape " + shape_text() + ", expected (" + std::to_string(height) + ", " +
                     std::to_string(width) + ", " + (channels >= 0 ? std::to_string(channels) : "channels") +
                     "): (height, width, channels)");
  Image image(static_cast<int>(w), static_cast<int>(h), static_cast<int>(c));
  std::memcpy(image.pixels.data(), a.data(), image.pixels.size() * sizeof(float));
  return image;
}

std::string word(const py::handle& value) {
  if (py::isinstance<py::str>(value)) return value.cast<std::string>();
  if (py::isinstance<PyFilter>(value)) return value.cast<const PyFilter&>().filter->spec();
  if (py::isinstance<py::float_>(value)) return py::repr(value);
  return py::str(value);
}

std::vector<std::string> option_words(const py::dict& options, const std::set<std::string>& known,
                                      const std::set<std::string>& flags) {
  std::vector<std::string> words;
  for (const auto& [key, value] : options) {
    const std::string k = py::str(key);
    if (!known.count(k) && !flags.count(k)) throw py::type_error("unexpected keyword argument '" + k + "'");
    std::string option = "--" + k;
    std::replace(option.begin(), option.end(), '_', '-');
    if (flags.count(k)) {
      if (!py::isinstance<py::bool_>(value)) throw py::type_error(k + ": expected True or False");
      if (value.cast<bool>()) words.push_back(option);
    } else if (!value.is_none()) {
      words.push_back(option + "=" + word(value));
    }
  }
  return words;
}

void parse_words(CLI::App& app, std::vector<std::string> words) {
  std::reverse(words.begin(), words.end());  // CLI11 takes them last first
  try {
    app.parse(words);
  } catch (const CLI::ParseError& e) {
    throw InputError(first_line(e.what()));
  }
}

void check_python(const std::function<void()>& then) {
  py::gil_scoped_acquire gil;
  if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  if (then) then();
}

void emit_notes(const std::vector<std::string>& notes) {
  if (notes.empty()) return;
  const py::object warn = py::module_::import("warnings").attr("warn");
  for (const std::string& n : notes) warn(n, g_note_category, 2);
}

namespace {

py::dict device_dict(const DeviceInfo& d, int default_index) {
  py::dict r;
  r["index"] = d.index;
  r["platform"] = d.platform;
  r["platform_version"] = d.platform_version;
  r["name"] = d.name;
  r["version"] = d.version;
  r["driver_version"] = d.driver_version;
  r["type"] = device_type_name(d.type);
  r["compute_units"] = d.compute_units;
  r["global_mem"] = d.global_mem;
  r["max_alloc"] = d.max_alloc;
  r["max_work_group"] = d.max_work_group;
  r["fp64"] = d.fp64;
  r["fp16"] = d.fp16;
  r["default"] = d.index == default_index;
  return r;
}

template <class F>
py::object vectorised(F f, const py::handle& x) {
  return py::vectorize(f)(py::array_t<double, py::array::forcecast>::ensure(x));
}

void bind_errors(py::module_& m) {
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<DeviceError> device_error(m, "DeviceError", PyExc_RuntimeError);
  input_error.doc() =
      "Bad input (a filter spec, an option's value, a scene file, an array's shape): the message is "
      "the one line `accumcl` prints before it exits with status 2.";
  device_error.doc() = "An OpenCL failure (no platform, a kernel build, out of resources): exit status 1 in the command.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(input_error.ptr(), first_line(e.what()).c_str());
    } catch (const BuildError& e) {
      PyErr_SetString(device_error.ptr(), e.what());  // with the compiler's log, as the command
    } catch (const DeviceError& e) {
      PyErr_SetString(device_error.ptr(), first_line(e.what()).c_str());
    } catch (const cl::Error& e) {
      PyErr_SetString(device_error.ptr(), (std::string(e.what()) + " failed: " + cl_error_name(e.err())).c_str());
    } catch (const IoError& e) {
      PyErr_SetString(PyExc_RuntimeError, first_line(e.what()).c_str());
    }
  });
  // Notes the command prints on stderr ("the comb: one pass, --samples ignored").
  g_note_category = PyErr_NewExceptionWithDoc(
      "accumcl.Note", "A note the command would print on stderr (a warning category).", PyExc_UserWarning, nullptr);
  m.attr("Note") = g_note_category;  // a new reference, which the module's attribute keeps
}

void bind_devices(py::module_& m) {
  py::class_<Device>(m, "Device",
                     "An OpenCL device, opened once per process and shared by everything given it.\n\n"
                     "Device(index=None): None takes $ACCUMCL_DEVICE, else the first CPU device (PoCL), "
                     "as `accumcl --device` does; an index counts over every platform (accumcl.devices()).")
      .def(py::init([](const py::object& index) { return device_of(index); }), py::arg("index") = py::none())
      .def_property_readonly("index", [](const Device& d) { return d.info().index; })
      .def_property_readonly("name", [](const Device& d) { return d.info().name; })
      .def_property_readonly("platform", [](const Device& d) { return d.info().platform; })
      .def_property_readonly("version", [](const Device& d) { return d.info().version; })
      .def_property_readonly("info", [](const Device& d) { return device_dict(d.info(), -2); },
                             "The device's properties as a dict (the keys of accumcl.devices()).")
      .def("__repr__", [](const Device& d) {
        return "accumcl.Device(" + std::to_string(d.info().index) + ")  # " + d.info().name + ", " + d.info().platform;
      });
  m.def(
      "devices",
      [] {
        const std::vector<DeviceInfo> all = without_gil([] { return list_devices(); });
        const int def = default_device_index(all);
        py::list out;
        for (const DeviceInfo& d : all) out.append(device_dict(d, def));
        return out;
      },
      "Every OpenCL device of every platform, as dicts (index, platform, name, version, type, compute_units, "
      "global_mem, max_alloc, fp64, fp16, default), in the order `accumcl devices` lists them; 'default' marks "
      "the one device=None opens.");
}

void bind_images(py::module_& m) {
  m.def(
      "read_image",
      [](const std::string& path) { return to_array(without_gil([&] { return read_image(path); })); },
      py::arg("path"),
      "Reads an image file (any format OpenImageIO knows) as float32 (height, width, channels), linear: "
      "8-bit k becomes k/255, 16-bit k/65535. InputError naming the path when it cannot be read.");
  m.def(
      "write_image",
      [](const std::string& path, const py::handle& image, const std::string& transfer,
         const std::string& exr_compression, int png_compression) {
        WriteOptions w;
        if (transfer == "linear") w.transfer = Transfer::Linear;
        else if (transfer == "srgb") w.transfer = Transfer::Srgb;
        else throw InputError("--transfer " + transfer + ": expected linear or srgb");
        check_exr_compression(exr_compression);
        w.exr_compression = exr_compression;
        w.png_compression = static_cast<int>(cli::parse_integer_option("--png-compression",
                                                                       std::to_string(png_compression), 0, 9));
        check_image_extension(path);
        const Image im = from_array(image, "image");
        without_gil([&] { write_image(path, im, w); });
      },
      py::arg("path"), py::arg("image"), py::arg("transfer") = "linear", py::arg("exr_compression") = "zip",
      py::arg("png_compression") = 0,
      "Writes an array (height, width, channels) by extension, as `accumcl render` writes its frames: .exr and "
      ".tif as float32 (negative values and full precision kept), .png/.ppm/.pgm/.jpg as 8 bits (clamped, "
      "rounded to nearest; transfer='srgb' encodes first). Written under a temporary name and renamed: no "
      "half-written file is ever left under `path`.");
}

void bind_filters(py::module_& m) {
  py::class_<PyFilter>(m, "Filter",
                       "A temporal (or spatial) filter h, normalised so that its integral is 1.\n\n"
                       "Filter(spec): spec as `accumcl --filter` takes it, NAME[:key=value,...], e.g. "
                       "'gaussian:sigma=0.5' (accumcl.filter_kinds() lists the names and keys). Time in "
                       "frames, frequency in cycles per frame. h, H, cdf and integral take scalars or arrays "
                       "(broadcast as numpy does) and give float64 of the same shape.")
      .def(py::init([](const std::string& spec) {
             std::string note;
             PyFilter f{parse_filter(spec, &note)};
             if (!note.empty()) emit_notes({note});
             return f;
           }),
           py::arg("spec"))
      .def(
          "h", [](const PyFilter& f, const py::handle& t) {
            auto flt = f.filter;
            return vectorised([flt](double x) { return flt->evaluate(x); }, t);
          },
          py::arg("t"), "h(t); 0 outside the support (the comb is 0 everywhere: it is a delta).")
      .def(
          "H", [](const PyFilter& f, const py::handle& freq) {
            auto flt = f.filter;
            return vectorised([flt](double x) { return flt->frequency_response(x); }, freq);
          },
          py::arg("f"),
          "The frequency response integral h(t) cos(2 pi f t) dt, f in cycles per frame: the whole Fourier "
          "transform of an even filter (transform() gives the complex one of a shutter curve).")
      .def(
          "transform",
          [](const PyFilter& f, const py::handle& freq) {
            auto flt = f.filter;
            return vectorised([flt](double x) { return flt->transform(x); }, freq);
          },
          py::arg("f"), "The complex Fourier transform integral h(t) exp(-2 pi i f t) dt (complex128).")
      .def(
          "cdf", [](const PyFilter& f, const py::handle& t) {
            auto flt = f.filter;
            return vectorised([flt](double x) { return flt->cdf(x); }, t);
          },
          py::arg("t"),
          "The signed CDF integral_{-R}^{t} h (negative lobes subtract): 0 below the support, 1 above, 1/2 at "
          "t = 0 for an even filter.")
      .def(
          "abs_cdf", [](const PyFilter& f, const py::handle& t) {
            auto flt = f.filter;
            return vectorised([flt](double x) { return flt->abs_cdf(x); }, t);
          },
          py::arg("t"), "The CDF of |h| / integral |h|, which importance sampling inverts.")
      .def(
          "inverse_abs_cdf", [](const PyFilter& f, const py::handle& u) {
            auto flt = f.filter;
            return vectorised([flt](double x) { return flt->inverse_abs_cdf(x); }, u);
          },
          py::arg("u"), "The smallest t with abs_cdf(t) >= u, u in [0, 1].")
      .def(
          "integral",
          [](const PyFilter& f, const py::handle& a, const py::handle& b) {
            auto flt = f.filter;
            return py::vectorize([flt](double x, double y) { return flt->integral(x, y); })(
                py::array_t<double, py::array::forcecast>::ensure(a),
                py::array_t<double, py::array::forcecast>::ensure(b));
          },
          py::arg("a"), py::arg("b"), "integral_a^b h = cdf(b) - cdf(a) (negative when a > b).")
      .def_property_readonly("radius", [](const PyFilter& f) { return f.filter->radius(); },
                             "h is 0 outside [-radius, radius]; 0 for the comb.")
      .def_property_readonly("support", [](const PyFilter& f) {
        return py::make_tuple(f.filter->support_begin(), f.filter->support_end());
      }, "The support's ends (begin, end): (-radius, radius) but for shutter curves.")
      .def_property_readonly("spec", [](const PyFilter& f) { return f.filter->spec(); },
                             "The spec with every parameter filled in; Filter(spec) gives the same filter.")
      .def_property_readonly("name", [](const PyFilter& f) { return f.filter->name(); })
      .def_property_readonly("is_even", [](const PyFilter& f) { return f.filter->is_even(); })
      .def_property_readonly("is_comb", [](const PyFilter& f) { return f.filter->is_comb(); })
      .def_property_readonly("abs_integral", [](const PyFilter& f) { return f.filter->abs_integral(); },
                             "integral |h|: above 1 exactly when the filter has negative lobes.")
      .def_property_readonly("breakpoints", [](const PyFilter& f) { return f.filter->breakpoints(); },
                             "Where h or a derivative is not smooth, the support's ends included.")
      .def("__repr__", [](const PyFilter& f) { return "accumcl.Filter('" + f.filter->spec() + "')"; })
      .def(py::pickle([](const PyFilter& f) { return f.filter->spec(); },
                      [](const std::string& spec) { return PyFilter{parse_filter(spec)}; }));

  m.def(
      "filter_kinds",
      [] {
        py::list out;
        for (const FilterKind& k : filter_kinds()) {
          py::dict d, keys;
          d["name"] = k.name;
          d["aliases"] = k.aliases;
          for (const auto& [key, def] : k.keys) keys[py::str(key)] = def;
          for (const auto& [key, def] : k.text_keys) keys[py::str(key)] = def;
          d["keys"] = keys;
          out.append(d);
        }
        return out;
      },
      "Every kind of filter Filter() takes, as dicts: name, aliases, keys (each key with its default), in the "
      "order `accumcl filters` lists them.");
}

void bind_schedule(py::module_& m) {
  // A schedule as a structured array: Pass's fields, in its order.
  PYBIND11_NUMPY_DTYPE(Pass, t, weight, dx, dy, lu, lv);
  m.def(
      "schedule",
      [](const py::object& filter, const py::kwargs& kwargs) {
        py::dict options(kwargs);
        options["filter"] = filter;
        // The command's --frame, read as `accumcl schedule` reads it.
        std::string frame = "0";
        if (options.contains("frame")) {
          frame = word(options["frame"]);
          PyDict_DelItemString(options.ptr(), "frame");
        }
        CLI::App app;
        cli::ScheduleArgs args(app, cli::ScheduleArgs::Defaults{"", 16});
        parse_words(app, option_words(options,
                                      {"filter", "samples", "weighting", "points", "seed", "normalize",
                                       "scramble", "spatial", "shutter_offset"},
                                      {"joint"}));
        const cli::ScheduleSetup s = args.resolve();
        const std::int64_t k = cli::parse_integer_option("--frame", frame, -kMaxFrameNumber, kMaxFrameNumber);
        const Schedule sched = make_schedule(*s.filter, s.options, k);
        std::vector<std::string> notes = s.notes;
        notes.insert(notes.end(), sched.notes.begin(), sched.notes.end());
        emit_notes(notes);
        return py::array_t<Pass>(static_cast<py::ssize_t>(sched.passes.size()), sched.passes.data());
      },
      py::arg("filter"),
      "schedule(filter, *, samples=16, weighting='weighted', points='grid', seed=0, frame=0, normalize='sum',\n"
      "         scramble='owen', joint=False, spatial='gaussian:sigma=1', shutter_offset=0.0)\n\n"
      "The passes of one output frame as `accumcl schedule` prints them: a numpy structured array with fields "
      "t (frames from the frame's centre), weight, dx, dy (pixels; 0 unless joint) and lu, lv (the lens "
      "offsets of 3D scenes; 0 for 2D). filter: a spec or a Filter. Random draws are keyed by (seed, frame, "
      "pass, dimension). Bad values raise InputError with the command's message ('--samples: ...').");
}

}  // namespace

void bind_basics(py::module_& m) {
  bind_errors(m);
  bind_devices(m);
  bind_images(m);
  bind_filters(m);
  bind_schedule(m);
}

}  // namespace accumcl::python

PYBIND11_MODULE(_accumcl, m) {
  m.doc() = "The C++ core of the accumcl package (import accumcl, not this).";
  accumcl::python::bind_basics(m);
  accumcl::python::bind_buffers(m);
  accumcl::python::bind_render(m);
  accumcl::python::bind_batch(m);
}
