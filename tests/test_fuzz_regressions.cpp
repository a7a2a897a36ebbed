// Inputs the libFuzzer targets of tests/fuzz/ found (docs/sanitizers.md),
// each kept here as a plain test with the input that found it, so that the
// normal suite holds the fix. Name the target and what it found.
#include "accumcl/error.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/resample_plan.hpp"
#include "cli_runner.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <string>

namespace accumcl {
namespace {

// fuzz_frames: a printf-style placeholder with tens of thousands of digits
// ("%000...0d") overflowed the stack: std::regex recursed once per digit
// (a segfault in `render --out`, 50000 digits were enough). Any length is
// now scanned in a loop: zeros only are width 0, more than 4 significant
// digits are refused as too wide.
TEST(FuzzRegressions, PlaceholderWithTensOfThousandsOfDigitsIsScannedNotRecursed) {
  for (const std::size_t n : {std::size_t{1000}, std::size_t{50000}, std::size_t{200000}}) {
    const std::string zeros = "f.%" + std::string(n, '0') + "d.png";
    EXPECT_TRUE(has_frame_placeholder(zeros));
    EXPECT_EQ(frame_path(zeros, 7), "f.7.png");
    EXPECT_EQ(frame_pattern_parts(zeros), (std::pair<std::string, std::string>{"f.", ".png"}));
    const std::string wide = "f.%" + std::string(n, '1') + "d.png";
    EXPECT_THROW(frame_path(wide, 7), InputError);
    EXPECT_THROW(has_frame_placeholder(wide), InputError);
    // Digits that end in no 'd' are no placeholder; the '#' run is.
    const std::string no_d = "%" + std::string(n, '5') + "x.###.png";
    EXPECT_EQ(frame_path(no_d, 3), "%" + std::string(n, '5') + "x.003.png");
  }
  // The first placeholder wins, as before; %d after other '%'s is found.
  EXPECT_EQ(frame_path("a%b%%05d%d.exr", 42), "a%b%00042%d.exr");
  EXPECT_EQ(frame_path("x%3d.png", -5), "x -5.png");
  EXPECT_EQ(frame_path("x%03d.png", -5), "x-05.png");
}

TEST(FuzzRegressions, RenderOutWithTensOfThousandsOfDigitsExits2) {
  const std::string dir = testing::temp_dir("fuzz_long_placeholder");
  std::ofstream(dir + "/s.json") << R"({"width": 4, "height": 4, "objects": []})";
  const testing::CliResult r = testing::run_cli("render '" + dir + "/s.json' --out '" + dir + "/f.%" +
                                                std::string(60000, '9') + "d.png' --frames 0");
  EXPECT_EQ(r.status, 2) << r.err.substr(0, 300);
  EXPECT_NE(r.err.find("too wide"), std::string::npos) << r.err.substr(0, 300);
}

// fuzz_rate: a hexadecimal rate with a dot took the decimal route, its
// digits after the dot read as tenths: "0x1.1" gave 11/10 = 1.1 instead of
// strtod's 1.0625 (and "0x10.4" 16.3, not 16.25). Only a plain
// decimal becomes a ratio of integers now; every other form keeps its value.
TEST(FuzzRegressions, HexadecimalRateIsItsValueNotADecimalRatio) {
  EXPECT_DOUBLE_EQ(parse_rate("0x1.1").value(), 1.0625);
  EXPECT_DOUBLE_EQ(parse_rate("0x1.8").value(), 1.5);
  EXPECT_DOUBLE_EQ(parse_rate("0x10.4").value(), 16.25);
  EXPECT_DOUBLE_EQ(parse_rate("0x1.8p1").value(), 3.0);
  EXPECT_DOUBLE_EQ(parse_rate("0X1.1").value(), 1.0625);
  // Plain decimals are still exact ratios.
  const Rate ntsc = parse_rate("23.976");
  EXPECT_EQ(ntsc.num, 23976);
  EXPECT_EQ(ntsc.den, 1000);
  const Rate plus = parse_rate("+29.97");
  EXPECT_EQ(plus.num, 2997);
  EXPECT_EQ(plus.den, 100);
  EXPECT_DOUBLE_EQ(parse_rate("2.5e1").value(), 25.0);
  EXPECT_DOUBLE_EQ(parse_rate("24000/1001").value(), 24000.0 / 1001.0);
}

}  // namespace
}  // namespace accumcl
