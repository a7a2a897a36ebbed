// accumcl accum: replays a glAccum op sequence on image files.
//   accumcl accum [--color F] [--accum F] [--channels C] [--overflow P] OP ...
//   OP: clear:V  load:W:FILE  accum:W:FILE  add:V  mult:V  return:V:FILE
// load/accum read FILE into the colour buffer first; return writes the colour
// buffer to FILE. docs/accum.md.
#include "buffer_options.hpp"
#include "command.hpp"

#include "accumcl/accum_buffer.hpp"
#include "accumcl/device.hpp"
#include "accumcl/error.hpp"
#include "accumcl/image_io.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>

namespace accumcl::cli {
namespace {

struct Op {
  enum Kind { Clear, Load, Accum, Add, Mult, Return } kind = Clear;
  float value = 0;
  std::string file;
  std::string text;  // as given, for messages
  int index = 0;     // 1-based position
};

// Cut at 100 characters: room for a file name, not for a 300-digit value.
std::string op_name(const Op& op) { return "op " + std::to_string(op.index) + " '" + echo(op.text, 100) + "'"; }

Op parse_op(const std::string& text, int index) {
  Op op;
  op.text = text;
  op.index = index;
  const std::string where = op_name(op);
  const auto c1 = text.find(':');
  if (c1 == std::string::npos)
    throw InputError(where + ": expected NAME:VALUE[:FILE] (clear:V load:W:FILE accum:W:FILE add:V "
                             "mult:V return:V:FILE)");
  const std::string name = text.substr(0, c1);
  bool needs_file = false;
  if (name == "clear") op.kind = Op::Clear;
  else if (name == "add") op.kind = Op::Add;
  else if (name == "mult") op.kind = Op::Mult;
  else if (name == "load") op.kind = Op::Load, needs_file = true;
  else if (name == "accum") op.kind = Op::Accum, needs_file = true;
  else if (name == "return") op.kind = Op::Return, needs_file = true;
  else
    throw InputError(where + ": unknown op '" + echo(name) +
                     "' (expected clear, load, accum, add, mult or return)");
  const auto c2 = needs_file ? text.find(':', c1 + 1) : std::string::npos;
  if (needs_file && c2 == std::string::npos)
    throw InputError(where + ": expected " + name + ":VALUE:FILE");
  const std::string value = text.substr(c1 + 1, needs_file ? c2 - c1 - 1 : std::string::npos);
  char* end = nullptr;
  const float v = value.empty() ? NAN : std::strtof(value.c_str(), &end);
  if (value.empty() || *end != '\0' || !std::isfinite(v)) {
    // A finite double that overflowed float (3.5e38) is out of range, not "no number".
    const double d = value.empty() ? NAN : std::strtod(value.c_str(), &end);
    if (!value.empty() && *end == '\0' && std::isfinite(d))
      throw InputError(where + ": '" + echo(value) +
                       "' is beyond float range (at most about 3.4e38 in magnitude; accum values are float)");
    throw InputError(where + ": '" + echo(value) + "' is not a finite number");
  }
  op.value = v;
  if (needs_file) {
    op.file = text.substr(c2 + 1);
    if (op.file.empty()) throw InputError(where + ": no file name after the value");
  }
  return op;
}

struct Args {
  std::vector<std::string> ops;
  int device = -1;
};

int run(const Args& args, const BufferArgs& buffer_args) {
  BufferSetup setup = buffer_args.resolve();
  std::vector<Op> ops;
  for (std::size_t i = 0; i < args.ops.size(); ++i)
    ops.push_back(parse_op(args.ops[i], static_cast<int>(i) + 1));

  // Every input is checked before anything runs: same size, readable.
  int width = 0, height = 0, file_channels = 0;
  std::string first;
  for (const Op& op : ops) {
    if (op.kind != Op::Load && op.kind != Op::Accum) continue;
    ImageSpec spec;
    try {
      spec = read_image_spec(op.file);
    } catch (const InputError& e) {
      throw InputError(op_name(op) + ": " + e.what());
    } catch (const IoError& e) {
      throw InputError(op_name(op) + ": " + e.what());
    }
    if (first.empty()) {
      width = spec.width;
      height = spec.height;
      file_channels = spec.channels;
      first = op_name(op);
    } else if (spec.width != width || spec.height != height) {
      throw InputError(op_name(op) + ": " + op.file + " is " + std::to_string(spec.width) + "x" +
                       std::to_string(spec.height) + ", but " + first + " is " +
                       std::to_string(width) + "x" + std::to_string(height));
    }
  }
  if (first.empty())
    throw InputError("no load: or accum: op: at least one input image gives the buffer's size");
  AccumConfig cfg = setup.config;
  cfg.width = width;
  cfg.height = height;
  if (cfg.channels == 0) cfg.channels = std::min(file_channels, 4);

  std::vector<double> weights;
  for (const Op& op : ops)
    if (op.kind == Op::Load || op.kind == Op::Accum) weights.push_back(op.value);
  for (const std::string& w : weight_warnings(cfg.accum, weights)) warn(w);

  const Device device = Device::open(args.device);
  AccumBuffer buffer(device, cfg);
  for (const Op& op : ops) {
    switch (op.kind) {
      case Op::Clear: buffer.clear(op.value); break;
      case Op::Add: buffer.add(op.value); break;
      case Op::Mult: buffer.mult(op.value); break;
      case Op::Load:
      case Op::Accum: {
        Image im;
        try {
          im = read_image(op.file);
        } catch (const InputError& e) {
          throw InputError(op_name(op) + ": " + e.what());
        } catch (const IoError& e) {
          throw InputError(op_name(op) + ": " + e.what());
        }
        if (im.channels < cfg.channels)
          throw InputError(op_name(op) + ": " + op.file + " has " + std::to_string(im.channels) +
                           " channel(s), the buffer " + std::to_string(cfg.channels) +
                           " (see --channels)");
        if (im.channels != cfg.channels) {  // keep the first cfg.channels channels
          Image cut(im.width, im.height, cfg.channels);
          for (int y = 0; y < im.height; ++y)
            for (int x = 0; x < im.width; ++x)
              for (int c = 0; c < cfg.channels; ++c) cut.at(x, y, c) = im.at(x, y, c);
          im = std::move(cut);
        }
        buffer.upload_color(im);
        if (op.kind == Op::Load) buffer.load(op.value);
        else buffer.accum(op.value);
        break;
      }
      case Op::Return: {
        buffer.ret(op.value);
        const Image out = buffer.download_color();
        // Overflow to infinity is what the format does (fp16 past 65504),
        // faithfully emulated; a note says how much of the image it took.
        const auto inf = std::count_if(out.pixels.begin(), out.pixels.end(), [](float v) { return std::isinf(v); });
        if (inf > 0)
          note(op_name(op) + ": " + std::to_string(inf) + " of " + std::to_string(out.pixels.size()) +
               " values are infinite (" +
               (cfg.accum == AccumFormat::Fp16 ? "fp16 holds at most 65504 in magnitude: the buffer overflowed, as the format does"
                                               : "beyond float range, or infinite in an input") + ")");
        write_image(op.file, out);
        break;
      }
    }
  }
  buffer.finish();
  return 0;
}

Subcommand setup(CLI::App& root) {
  CLI::App* app = root.add_subcommand(
      "accum", "Replay glAccum ops on image files: clear:V load:W:FILE accum:W:FILE add:V mult:V return:V:FILE");
  auto args = std::make_shared<Args>();
  auto buffer = std::make_shared<BufferArgs>(*app, BufferArgs::Which{false});
  app->add_option("ops", args->ops, "The ops, in order")->required()->type_name("OP");
  add_device_option(*app, args->device);
  return {app, [args, buffer] { return run(*args, *buffer); }};
}

}  // namespace
ACCUMCL_REGISTER_SUBCOMMAND(50, setup);
}  // namespace accumcl::cli
