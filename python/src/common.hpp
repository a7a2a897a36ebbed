// Shared pieces of the Python module accumcl._accumcl (docs/python.md): the
// device cache, numpy <-> Image, the options as command-line words, the GIL
// and Ctrl-C.
#pragma once

#include "accumcl/device.hpp"
#include "accumcl/image_io.hpp"

#include <CLI/CLI.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <functional>
#include <set>
#include <string>
#include <vector>

namespace accumcl::python {

namespace py = pybind11;

// `device=`: None (the default device: $ACCUMCL_DEVICE, else the first CPU
// device, as the command's), an index (as --device), or a Device. Each device
// is opened once per process and kept (its program cache with it), so the
// kernels are built once whatever number of objects use them.
Device device_of(const py::handle& device);

// An Image as a float32 array of shape (height, width, channels), row 0 the top.
py::array_t<float> to_array(const Image& image);
// A float array (height, width, channels), or (height, width) for one channel,
// as an Image. InputError naming `what` for another shape; width, height and
// channels must match where given (>= 0).
Image from_array(const py::handle& array, const std::string& what, int width = -1, int height = -1,
                 int channels = -1);

// The text a command-line option would carry for a Python value: a str as
// it is, a float as repr() (the shortest text that reads back to it), a
// Filter as its spec, anything else as str().
std::string word(const py::handle& value);

// Keyword options as the command's words: each key of `options` whose value
// is not None becomes "--key=value" (underscores as dashes); the keys in
// `flags` take True or False and become "--key" when True. A key not in
// `known` is a TypeError, as Python's own keyword arguments.
std::vector<std::string> option_words(const py::dict& options, const std::set<std::string>& known,
                                      const std::set<std::string>& flags);
// Parses `words` into `app` (the command's own option classes bound to it);
// a CLI11 parse failure becomes InputError with its first line.
void parse_words(CLI::App& app, std::vector<std::string> words);

// Runs f() without the GIL.
template <class F>
auto without_gil(F&& f) -> decltype(f()) {
  py::gil_scoped_release release;
  return f();
}

// From code running without the GIL: takes it, runs the Python signal
// handlers (Ctrl-C raises KeyboardInterrupt there) and then `then` (a
// progress callback, may be empty); a Python exception is thrown on as
// py::error_already_set, which unwinds the library's call and reaches the
// caller as that exception.
void check_python(const std::function<void()>& then = {});

// Each note as a Python warning of category accumcl.Note (stderr by default,
// filterable with the warnings module).
void emit_notes(const std::vector<std::string>& notes);
// The warning category (set when the module is initialised).
extern py::handle g_note_category;

void bind_basics(py::module_& m);   // errors, devices, images, filters, schedules
void bind_buffers(py::module_& m);  // AccumBuffer, TBuffer
void bind_render(py::module_& m);   // Scene, Renderer
void bind_batch(py::module_& m);    // study, resample

}  // namespace accumcl::python
