#include "buffer_options.hpp"

#include "command.hpp"
#include "schedule_options.hpp"

#include "accumcl/error.hpp"

#include <cmath>
#include <sstream>

namespace accumcl::cli {

BufferArgs::BufferArgs(CLI::App& app, Which which) {
  app.add_option("--color", color_, "Colour buffer: fp32 or unorm8 (8 bits, rounded to nearest)")
      ->type_name("F")
      ->capture_default_str();
  app.add_option("--accum", accum_, "Accumulation buffer: fp32, fp64, fp32c (compensated), fp16 or snorm16 (Mesa's)")
      ->type_name("F")
      ->capture_default_str();
  app.add_option("--overflow", overflow_, "snorm16 overflow: wrap (as Mesa) or saturate")
      ->type_name("P")
      ->capture_default_str();
  app.add_option("--channels", channels_, "Channels per pixel, 1 to 4 (default: from the input)")
      ->type_name("C");
  if (which.hardware)
    app.add_option("--hardware", hardware_, "accum (signed weights) or tbuffer:M (3dfx T-buffer, M = 2, 4, 8)")
        ->type_name("H")
        ->capture_default_str();
}

BufferSetup BufferArgs::resolve() const {
  BufferSetup s;
  s.config.color = with_option("--color", [&] { return parse_color_format(color_); });
  s.config.accum = with_option("--accum", [&] { return parse_accum_format(accum_); });
  s.config.overflow = with_option("--overflow", [&] { return parse_overflow(overflow_); });
  if (!channels_.empty())
    s.config.channels = static_cast<int>(parse_integer_option("--channels", channels_, 1, 4));
  s.hardware = parse_hardware(hardware_);  // its messages name --hardware
  return s;
}

std::vector<std::string> weight_warnings(AccumFormat format, const std::vector<double>& weights) {
  std::vector<std::string> out;
  for (double w : weights) {
    if (w == 0) continue;
    const double step = std::fabs(w) * (1.0 / 255.0);  // the contribution of a 1/255 colour
    std::ostringstream m;
    m.precision(6);
    if (format == AccumFormat::Snorm16 && step * 32767.0 < 1.0) {
      m << "snorm16 cannot represent weight " << w << ": " << std::fabs(w)
        << " * (1/255) * 32767 = " << step * 32767.0
        << " < 1, so a dim colour's contribution truncates to 0 (use --accum fp32 or fewer passes)";
      out.push_back(m.str());
      break;
    }
    if (format == AccumFormat::Fp16 && step < std::ldexp(1.0, -25)) {
      m << "fp16 cannot represent weight " << w << ": " << std::fabs(w) << " * (1/255) = " << step
        << " is below half the smallest binary16 subnormal and rounds to 0 (use --accum fp32)";
      out.push_back(m.str());
      break;
    }
  }
  return out;
}

}  // namespace accumcl::cli
