// libFuzzer target: `accumcl accum`'s op words (clear:V load:W:FILE
// accum:W:FILE add:V mult:V return:V:FILE), parsed by parse_op in
// host/cli/cmd_accum.cpp, and the buffer's format words (parse_color_format,
// parse_accum_format, parse_overflow). parse_op is local to cmd_accum.cpp, so
// this file compiles that file in; only the parsing runs (no image is read,
// no device opened). An accepted op has a finite value and, for
// load/accum/return, a file name.
#include "fuzz_common.hpp"

#include "../../host/cli/cmd_accum.cpp"

// The registry and note()/warn() it registers with come from
// host/cli/command.cpp, in the accumcl_fuzz_cli library (main.cpp, with its
// main(), is left out).

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace accumcl;
  const std::string text = fuzz::text_of(data, size);
  fuzz::accepts([&] { parse_color_format(text); });
  fuzz::accepts([&] { parse_accum_format(text); });
  fuzz::accepts([&] { parse_overflow(text); });
  cli::Op op;
  if (!fuzz::accepts([&] { op = cli::parse_op(text, 1); })) return 0;
  FUZZ_CHECK(std::isfinite(op.value), text);
  FUZZ_CHECK(op.text == text && op.index == 1, text);
  const bool has_file = op.kind == cli::Op::Load || op.kind == cli::Op::Accum || op.kind == cli::Op::Return;
  FUZZ_CHECK(has_file == !op.file.empty(), text);
  return 0;
}
