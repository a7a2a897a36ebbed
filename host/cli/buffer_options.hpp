// The buffer options shared by every command that accumulates (`accum`,
// `render`, `resample`): --color, --accum, --overflow, --channels and
// (optionally) --hardware. The ops and formats: docs/accum.md; --hardware
// and the render options: docs/render.md.
//
// Usage, in a subcommand's setup:
//   auto buf = std::make_shared<BufferArgs>(*app);                 // with --hardware
//   auto buf = std::make_shared<BufferArgs>(*app, BufferArgs::Which{.hardware = false});
//   return {app, [buf] { const BufferSetup b = buf->resolve(); ... }};
// The object must stay where it is until the command has run (CLI11 writes
// into it while parsing), hence the shared_ptr.
#pragma once

#include "accumcl/accum_buffer.hpp"
#include "accumcl/renderer.hpp"

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace accumcl::cli {

// What the options resolve to.
struct BufferSetup {
  // color, accum and overflow as given; width and height 0 (the caller sets
  // them); channels as given by --channels, or 0 when it was not (the caller
  // picks its default).
  AccumConfig config{0, 0, 0};
  // --hardware, through parse_hardware (accum when the option is not added).
  Hardware hardware;
};

class BufferArgs {
 public:
  struct Which {
    bool hardware = true;  // add --hardware
  };

  explicit BufferArgs(CLI::App& app) : BufferArgs(app, Which{}) {}
  BufferArgs(CLI::App& app, Which which);
  BufferArgs(const BufferArgs&) = delete;
  BufferArgs& operator=(const BufferArgs&) = delete;

  // Checks the values given; throws InputError naming the option
  // ("--accum: unknown accumulation format 'fp8' ..."). Call after parsing.
  BufferSetup resolve() const;

 private:
  std::string color_ = "fp32", accum_ = "fp32", overflow_ = "wrap", channels_, hardware_ = "accum";
};

// Warnings for weights a format cannot represent: snorm16 where
// |w|*(1/255)*32767 < 1 (a one-step 8-bit colour then truncates to 0), fp16
// where |w|/255 is below half the smallest binary16 subnormal (2^-25).
// Empty when every weight is representable; at most one line per format.
std::vector<std::string> weight_warnings(AccumFormat format, const std::vector<double>& weights);

}  // namespace accumcl::cli
