// Counts (accumcl/count.hpp): one reading for every option and environment
// variable that takes a whole number of things. Issue 29: --max-samples took
// 1e3 and " 64" where ACCUMCL_MAX_ALLOC_BYTES refused them; now each refuses
// the same inputs, in the same words, naming itself.
#include "accumcl/count.hpp"
#include "accumcl/error.hpp"
#include "cli_runner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

namespace accumcl {
namespace {

// What is not a count: signs, spaces, exponents, fractions, hex, suffixes,
// separators, other scripts' digits, nothing at all.
const std::vector<std::string> kMalformed = {"1e3", " 64", "64 ", "+64", "-64", "0x40", "64.0", "6_4",
                                             "6,4", "64k", "\xd9\xa6\xd9\xa4", "", "\t64", "64\n"};

TEST(Count, DecimalDigitsWithinTheRange) {
  EXPECT_EQ(parse_count("N", "64", 1, 100), 64u);
  EXPECT_EQ(parse_count("N", "0064", 1, 100), 64u);  // leading zeros are decimal, not octal
  EXPECT_EQ(parse_count("N", "1", 1, 100), 1u);
  EXPECT_EQ(parse_count("N", "100", 1, 100), 100u);
  EXPECT_EQ(parse_count("N", "0", 0, 0), 0u);
  EXPECT_EQ(parse_count("N", "18446744073709551615", 0, UINT64_MAX), UINT64_MAX);
  EXPECT_EQ(parse_count("N", "9223372036854775808", 1, std::uint64_t(1) << 63), std::uint64_t(1) << 63);
  auto refused = [](const std::string& text, std::uint64_t lo, std::uint64_t hi) {
    try {
      parse_count("--opt", text, lo, hi, "a count");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(taken)");
  };
  for (const std::string& bad : kMalformed)
    EXPECT_EQ(refused(bad, 1, 100),
              "--opt: expected a count from 1 to 100 (decimal digits only), got '" + bad + "'")
        << bad;
  for (const std::string past : {"0", "101", "18446744073709551616", "99999999999999999999999"})
    EXPECT_EQ(refused(past, 1, 100), "--opt: expected a count from 1 to 100 (decimal digits only), got '" + past + "'")
        << past;
  // A value too long to repeat whole is cut (echo()).
  const std::string digits(300, '9');
  const std::string long_message = refused(digits, 1, 100);
  EXPECT_LT(long_message.size(), 140u) << long_message;
  EXPECT_NE(long_message.find("(300 characters)"), std::string::npos) << long_message;
}

// Every count of the command, each given the malformed values the issue
// found accepted (1e3, " 64"; the rest of kMalformed above): exit 2, one line, the option's
// or variable's name first, the same words.
TEST(CountCli, EveryCountOptionAndVariableRefusesTheSameInputs) {
  const std::string dir = testing::temp_dir("counts_cli");
  const std::string scene = dir + "/s.json";
  std::ofstream(scene) << R"({"width": 8, "height": 4, "frames": [0, 0], "objects": [{"type": "fence", "period": 4}]})";
  const std::string render = "render '" + scene + "' --out '" + dir + "/o.exr' ";
  const std::string resample = "resample --in '" + dir + "/in.####.exr' --in-rate 2 --out '" + dir +
                               "/r.####.exr' --out-rate 1 --filter box ";
  const std::string study = "study '" + scene + "' --out '" + dir + "/study' --no-plots ";
  struct Count {
    std::string name, command;  // command + the value (quoted) makes the run
    std::string env = "";       // or the variable set to the value before `command`
  };
  const std::vector<Count> counts = {
      {"--samples", "schedule --filter box --samples "},
      {"--samples", render + "--samples "},
      {"--spatial-samples", render + "--spatial-samples "},
      {"--max-samples", render + "--samples auto --max-samples "},
      {"--hardware tbuffer:M", render + "--weighting importance --samples 4 --hardware tbuffer:"},
      {"--device", render + "--device "},
      {"--frame", "schedule --filter box --samples 2 --frame "},
      {"--channels", "accum clear:0 --channels "},
      {"--threads", resample + "--threads "},
      {"--png-compression", resample + "--png-compression "},
      {"--png-level", render + "--png-level "},
      {"--write-threads", render + "--write-threads "},
      {"--samples", "filters --filter box --csv --samples "},
      {"--samples", study + "--samples "},
      {"--seeds", study + "--seeds "},
      {"--repeats", study + "--repeats "},
      {"--spatial-samples", study + "--spatial-samples "},
      {"ACCUMCL_MAX_ALLOC_BYTES", render, "ACCUMCL_MAX_ALLOC_BYTES"},
      {"ACCUMCL_DEVICE", render, "ACCUMCL_DEVICE"},
  };
  for (const Count& c : counts) {
    for (const std::string bad : {"1e3", " 64"}) {
      const auto r = c.env.empty() ? testing::run_cli(c.command + "'" + bad + "'")
                                   : testing::run_cli(c.command, c.env + "='" + bad + "'");
      SCOPED_TRACE(c.command.substr(0, 40) + " " + c.name + " '" + bad + "'");
      EXPECT_EQ(r.status, 2) << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
      EXPECT_EQ(r.err.rfind("accumcl: " + c.name + ": expected ", 0), 0u) << r.err;
      EXPECT_NE(r.err.find(" (decimal digits"), std::string::npos) << r.err;
      EXPECT_NE(r.err.find("got '" + bad + "'"), std::string::npos) << r.err;
    }
  }
  // Leading zeros are a count everywhere: 04 passes of the T-buffer.
  const auto ok = testing::run_cli(render + "--weighting importance --samples 004 --hardware tbuffer:04 --quiet");
  EXPECT_EQ(ok.status, 0) << ok.err;
  const auto frame = testing::run_cli("schedule --filter box --samples 2 --points random --frame -3");
  EXPECT_EQ(frame.status, 0) << frame.err;
}

}  // namespace
}  // namespace accumcl
