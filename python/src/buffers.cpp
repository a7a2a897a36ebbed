// accumcl._accumcl: AccumBuffer and TBuffer over numpy arrays, the ops of
// `accumcl accum` (docs/accum.md).
#include "common.hpp"

#include "buffer_options.hpp"

#include "accumcl/accum_buffer.hpp"
#include "accumcl/count.hpp"
#include "accumcl/error.hpp"
#include "accumcl/tbuffer.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <memory>

namespace accumcl::python {
namespace {

// An op's value as `accumcl accum` reads OP:VALUE: the text (repr() of a
// float) through strtof, finite and within float range, with its messages.
float op_value(const std::string& op, const py::handle& value) {
  if (!py::isinstance<py::float_>(value) && !py::isinstance<py::int_>(value) &&
      !py::hasattr(value, "__float__"))
    throw py::type_error(op + ": expected a number");
  const std::string text = py::isinstance<py::int_>(value) ? std::string(py::str(value))
                                                             : std::string(py::repr(py::float_(py::reinterpret_borrow<py::object>(value))));
  char* end = nullptr;
  const float v = std::strtof(text.c_str(), &end);
  if (*end != '\0' || !std::isfinite(v)) {
    const double d = std::strtod(text.c_str(), &end);
    if (*end == '\0' && std::isfinite(d))
      throw InputError(op + ": '" + echo(text) +
                       "' is beyond float range (at most about 3.4e38 in magnitude; accum values are float)");
    throw InputError(op + ": '" + echo(text) + "' is not a finite number");
  }
  return v;
}

int size_value(const char* name, const py::handle& value, std::uint64_t hi) {
  if (!py::isinstance<py::int_>(value) || py::isinstance<py::bool_>(value))
    throw py::type_error(std::string(name) + ": expected an int");
  return static_cast<int>(parse_count(name, std::string(py::str(value)), 1, hi));
}

// An image for the colour buffer of `config`, as `accumcl accum` takes a
// file: the first config.channels channels of one with more; fewer is an
// InputError.
Image colour_image(const std::string& op, const py::handle& image, const AccumConfig& c) {
  Image im = from_array(image, op, c.width, c.height, -1);
  if (im.channels < c.channels)
    throw InputError(op + ": the image has " + std::to_string(im.channels) + " channel(s), the buffer " +
                     std::to_string(c.channels));
  if (im.channels == c.channels) return im;
  Image cut(im.width, im.height, c.channels);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      for (int ch = 0; ch < c.channels; ++ch) cut.at(x, y, ch) = im.at(x, y, ch);
  return cut;
}

AccumConfig buffer_config(const py::handle& width, const py::handle& height, const py::handle& channels,
                          const py::dict& formats) {
  CLI::App app;
  cli::BufferArgs args(app, cli::BufferArgs::Which{false});
  py::dict words = formats;
  words["channels"] = channels;
  parse_words(app, option_words(words, {"color", "accum", "overflow", "channels"}, {}));
  AccumConfig c = args.resolve().config;
  c.width = size_value("width", width, 1u << 30);
  c.height = size_value("height", height, 1u << 30);
  return c;
}

struct PyAccumBuffer {
  Device device;
  std::unique_ptr<AccumBuffer> buffer;
  const AccumConfig& config() const { return buffer->config(); }
  void upload(const std::string& op, const py::handle& image) {
    const Image im = colour_image(op, image, config());
    without_gil([&] { buffer->upload_color(im); });
  }
  py::array_t<float> colour() const {
    return to_array(without_gil([&] { return buffer->download_color(); }));
  }
};

struct PyTBuffer {
  Device device;
  std::unique_ptr<TBuffer> buffer;
};

const char* kAccumDoc =
    "The emulated accumulation buffer with glAccum's ops, bit for bit what `accumcl accum` computes "
    "(docs/accum.md; snorm16 equals Mesa's software buffer).\n\n"
    "AccumBuffer(width, height, channels=4, color='fp32', accum='fp32', overflow='wrap', device=None)\n"
    "color: the colour buffer, fp32 or unorm8 (each image is quantised to 8 bits first); accum: fp32, fp64, "
    "fp32c (compensated), fp16 or snorm16; overflow: snorm16's wrap (Mesa's) or saturate. Images are float "
    "arrays (height, width, channels) or (height, width) for one channel, row 0 the top row; an image with "
    "more channels gives its first `channels`. Values are float32, read as the command reads OP:VALUE.";

void bind_accum(py::module_& m) {
  py::class_<PyAccumBuffer>(m, "AccumBuffer", kAccumDoc)
      .def(py::init([](const py::object& width, const py::object& height, const py::object& channels,
                       const py::object& color, const py::object& accum, const py::object& overflow,
                       const py::object& device) {
             py::dict f;
             f["color"] = color;
             f["accum"] = accum;
             f["overflow"] = overflow;
             const AccumConfig c = buffer_config(width, height, channels, f);
             PyAccumBuffer b{device_of(device), nullptr};
             b.buffer = without_gil([&] { return std::make_unique<AccumBuffer>(b.device, c); });
             return b;
           }),
           py::arg("width"), py::arg("height"), py::arg("channels") = 4, py::arg("color") = "fp32",
           py::arg("accum") = "fp32", py::arg("overflow") = "wrap", py::arg("device") = py::none())
      .def(
          "clear", [](PyAccumBuffer& b, const py::object& v) { b.buffer->clear(op_value("clear", v)); },
          py::arg("value") = 0.0, "CLEAR v: every element = v (clamped to [-1, 1], as glClearAccum).")
      .def(
          "load",
          [](PyAccumBuffer& b, const py::object& w, const py::object& image) {
            const float weight = op_value("load", w);
            if (!image.is_none()) b.upload("load", image);
            b.buffer->load(weight);
          },
          py::arg("weight"), py::arg("image") = py::none(),
          "LOAD w: acc = w * colour; `image` (if given) is put in the colour buffer first.")
      .def(
          "accum",
          [](PyAccumBuffer& b, const py::object& w, const py::object& image) {
            const float weight = op_value("accum", w);
            if (!image.is_none()) b.upload("accum", image);
            b.buffer->accum(weight);
          },
          py::arg("weight"), py::arg("image") = py::none(),
          "ACCUM w: acc += w * colour; `image` (if given) is put in the colour buffer first.")
      .def(
          "add", [](PyAccumBuffer& b, const py::object& v) { b.buffer->add(op_value("add", v)); }, py::arg("value"),
          "ADD v: acc += v.")
      .def(
          "mult", [](PyAccumBuffer& b, const py::object& v) { b.buffer->mult(op_value("mult", v)); },
          py::arg("value"), "MULT v: acc *= v.")
      .def(
          "return_",
          [](PyAccumBuffer& b, const py::object& v) {
            b.buffer->ret(op_value("return", v));
            return b.colour();
          },
          py::arg("value") = 1.0,
          "RETURN v: colour = v * acc (clamped to [0, 1] for unorm8); returns the colour buffer, float32 "
          "(height, width, channels), as `accumcl accum ... return:V:FILE` writes it.")
      .def(
          "upload_color", [](PyAccumBuffer& b, const py::object& image) { b.upload("upload_color", image); },
          py::arg("image"), "Puts an image in the colour buffer (unorm8: rounded to 8 bits).")
      .def("color", &PyAccumBuffer::colour, "The colour buffer as float32 (height, width, channels).")
      .def(
          "values",
          [](const PyAccumBuffer& b) {
            const std::vector<double> v = without_gil([&] { return b.buffer->download_accum(); });
            const AccumConfig& c = b.config();
            py::array_t<double> a({c.height, c.width, c.channels});
            std::copy(v.begin(), v.end(), a.mutable_data());
            return a;
          },
          "The accumulation buffer as float64 in colour units (snorm16: raw / 32767), (height, width, channels).")
      .def(
          "raw",
          [](const PyAccumBuffer& b) {
            const std::vector<std::uint8_t> v = without_gil([&] { return b.buffer->download_accum_raw(); });
            return py::bytes(reinterpret_cast<const char*>(v.data()), v.size());
          },
          "The accumulation buffer's storage as bytes (snorm16: int16, fp16: binary16 bits, fp32c: (hi, lo) "
          "float pairs), for bit-exact comparisons.")
      .def_property_readonly("width", [](const PyAccumBuffer& b) { return b.config().width; })
      .def_property_readonly("height", [](const PyAccumBuffer& b) { return b.config().height; })
      .def_property_readonly("channels", [](const PyAccumBuffer& b) { return b.config().channels; })
      .def_property_readonly("color_format", [](const PyAccumBuffer& b) { return to_string(b.config().color); })
      .def_property_readonly("accum_format", [](const PyAccumBuffer& b) { return to_string(b.config().accum); })
      .def_property_readonly("overflow", [](const PyAccumBuffer& b) { return to_string(b.config().overflow); })
      .def_property_readonly("device", [](const PyAccumBuffer& b) { return b.device; })
      .def("__repr__", [](const PyAccumBuffer& b) {
        const AccumConfig& c = b.config();
        return "accumcl.AccumBuffer(" + std::to_string(c.width) + ", " + std::to_string(c.height) + ", " +
               std::to_string(c.channels) + ", color='" + to_string(c.color) + "', accum='" + to_string(c.accum) +
               "', overflow='" + to_string(c.overflow) + "')";
      });
}

void bind_tbuffer(py::module_& m) {
  py::class_<PyTBuffer>(m, "TBuffer",
                        "The 3dfx T-buffer: M sub-buffers of 8-bit colour, each pass committed to one, combined "
                        "at scan-out by an equal-weight average (docs/accum.md).\n\n"
                        "TBuffer(width, height, channels=4, samples=4, color='fp32', device=None); samples is "
                        "M, 2, 4 or 8; color the colour buffer the passes are drawn into.")
      .def(py::init([](const py::object& width, const py::object& height, const py::object& channels,
                       const py::object& samples, const py::object& color, const py::object& device) {
             py::dict f;
             f["color"] = color;
             const AccumConfig c = buffer_config(width, height, channels, f);
             const int m = size_value("samples", samples, 1u << 20);
             PyTBuffer b{device_of(device), nullptr};
             b.buffer = without_gil([&] { return std::make_unique<TBuffer>(b.device, c, m); });
             return b;
           }),
           py::arg("width"), py::arg("height"), py::arg("channels") = 4, py::arg("samples") = 4,
           py::arg("color") = "fp32", py::arg("device") = py::none())
      .def(
          "commit",
          [](PyTBuffer& b, int index, const py::object& image) {
            if (index < 0 || index >= b.buffer->samples())
              throw InputError("commit: sub-buffer " + std::to_string(index) + " (expected 0 to " +
                               std::to_string(b.buffer->samples() - 1) + ")");
            if (!image.is_none()) {
              const Image im = colour_image("commit", image, b.buffer->config());
              without_gil([&] { b.buffer->upload_color(im); });
            }
            b.buffer->commit(index);
          },
          py::arg("index"), py::arg("image") = py::none(),
          "Quantises the colour buffer (after putting `image` in it, if given) into sub-buffer `index`.")
      .def(
          "scanout",
          [](PyTBuffer& b) {
            b.buffer->scanout();
            return to_array(without_gil([&] { return b.buffer->download_color(); }));
          },
          "The average of the M sub-buffers, written to the colour buffer and returned as float32 "
          "(height, width, channels).")
      .def(
          "sub_buffers",
          [](const PyTBuffer& b) {
            const std::vector<std::uint8_t> v = without_gil([&] { return b.buffer->download_sub_buffers(); });
            const AccumConfig& c = b.buffer->config();
            py::array_t<std::uint8_t> a({b.buffer->samples(), c.height, c.width, c.channels});
            std::copy(v.begin(), v.end(), a.mutable_data());
            return a;
          },
          "The sub-buffers' 8-bit values, uint8 (M, height, width, channels).")
      .def_property_readonly("samples", [](const PyTBuffer& b) { return b.buffer->samples(); })
      .def_property_readonly("width", [](const PyTBuffer& b) { return b.buffer->config().width; })
      .def_property_readonly("height", [](const PyTBuffer& b) { return b.buffer->config().height; })
      .def_property_readonly("channels", [](const PyTBuffer& b) { return b.buffer->config().channels; });
}

}  // namespace

void bind_buffers(py::module_& m) {
  bind_accum(m);
  bind_tbuffer(m);
}

}  // namespace accumcl::python
