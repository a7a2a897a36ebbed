// `accumcl accum`: averaging images as glAccum does, the formats, and the
// exit-2 cases that name the op.
#include "accumcl/accum_buffer.hpp"
#include "accumcl/image_io.hpp"
#include "cli_runner.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <random>
#include <vector>

namespace accumcl {
namespace {

using testing::run_cli;
using testing::temp_dir;

int lines(const std::string& s) { return static_cast<int>(std::count(s.begin(), s.end(), '\n')); }

struct Frames {
  std::string dir;
  std::vector<std::vector<std::uint8_t>> bytes;  // per frame, the 8-bit values written
};

Frames write_frames(const std::string& name, int n, int w, int h, int c) {
  Frames f{temp_dir(name), {}};
  std::mt19937 rng(42);
  for (int k = 0; k < n; ++k) {
    Image im(w, h, c);
    std::vector<std::uint8_t> b(im.pixels.size());
    for (std::size_t i = 0; i < b.size(); ++i) {
      b[i] = static_cast<std::uint8_t>(rng() & 0xff);
      im.pixels[i] = b[i] / 255.0f;
    }
    write_image(f.dir + "/f" + std::to_string(k) + ".png", im);
    f.bytes.push_back(b);
  }
  return f;
}

TEST(AccumCommand, AveragesFourImagesLikeGlAccum) {
  const Frames f = write_frames("accum_avg", 4, 9, 5, 3);
  const std::string d = f.dir;
  const auto r = run_cli("accum --color unorm8 --accum snorm16 clear:0 accum:0.25:" + d + "/f0.png accum:0.25:" +
                         d + "/f1.png accum:0.25:" + d + "/f2.png accum:0.25:" + d + "/f3.png return:1:" + d +
                         "/avg.png");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const Image out = read_image(d + "/avg.png");
  ASSERT_EQ(out.width, 9);
  ASSERT_EQ(out.channels, 3);
  const float scale = 0.25f * 32767.0f;  // Mesa: value * 32767 once, then colour * scale
  for (std::size_t i = 0; i < out.pixels.size(); ++i) {
    // Mesa's arithmetic written out: each pass adds (GLshort)(c * scale), c = b * (1/255);
    // RETURN 1 packs acc/32767 to 8 bits, rounding to nearest.
    int acc = 0;
    for (const auto& b : f.bytes) acc += static_cast<int>(static_cast<float>(b[i]) * (1.0f / 255.0f) * scale);
    const float v = static_cast<float>(acc) * (1.0f / 32767.0f);
    const int expect = static_cast<int>(std::lround(v * 255.0f));
    const int got = static_cast<int>(std::lround(out.pixels[i] * 255.0f));
    EXPECT_EQ(got, expect) << "element " << i;
    // ... and within one step of the exact average, which truncation only lowers.
    double exact = 0;
    for (const auto& b : f.bytes) exact += b[i] / 4.0;
    EXPECT_LE(std::abs(got - exact), 1.0) << "element " << i;
  }
}

TEST(AccumCommand, Fp64AverageIsExactToFloatPrecision) {
  const Frames f = write_frames("accum_fp64", 4, 6, 4, 1);
  const std::string d = f.dir;
  const auto r = run_cli("accum --accum fp64 clear:0 load:0.25:" + d + "/f0.png accum:0.25:" + d +
                         "/f1.png accum:0.25:" + d + "/f2.png accum:0.25:" + d + "/f3.png return:1:" + d +
                         "/avg.exr");
  ASSERT_EQ(r.status, 0) << r.err;
  const Image out = read_image(d + "/avg.exr");
  for (std::size_t i = 0; i < out.pixels.size(); ++i) {
    double exact = 0;
    for (const auto& b : f.bytes) exact += (b[i] / 255.0) / 4.0;
    EXPECT_NEAR(out.pixels[i], exact, 1e-6) << "element " << i;
  }
}

TEST(AccumCommand, ChannelsKeepsTheFirstChannels) {
  const Frames f = write_frames("accum_channels", 1, 4, 3, 3);
  const auto r = run_cli("accum --channels 1 load:1:" + f.dir + "/f0.png return:1:" + f.dir + "/g.exr");
  ASSERT_EQ(r.status, 0) << r.err;
  const Image out = read_image(f.dir + "/g.exr");
  ASSERT_EQ(out.channels, 1);
  for (int i = 0; i < 12; ++i) EXPECT_NEAR(out.pixels[i], f.bytes[0][3 * i] / 255.0f, 1e-6);
}

TEST(AccumCommand, WarnsOnceWhenSnorm16CannotRepresentTheWeight) {
  const Frames f = write_frames("accum_warn", 1, 4, 3, 3);
  const std::string in = f.dir + "/f0.png";
  // 0.005 * (1/255) * 32767 = 0.64 < 1.
  const auto r = run_cli("accum --accum snorm16 clear:0 accum:0.005:" + in + " accum:0.005:" + in +
                         " accum:0.005:" + in + " return:1:" + f.dir + "/o.png");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("warning"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("snorm16"), std::string::npos) << r.err;
  // 0.01 * (1/255) * 32767 = 1.28: representable, no warning.
  const auto ok = run_cli("accum --accum snorm16 accum:0.01:" + in + " return:1:" + f.dir + "/o.png");
  ASSERT_EQ(ok.status, 0) << ok.err;
  EXPECT_EQ(ok.err, "");
}

TEST(AccumCommand, BadInputExits2NamingTheOp) {
  const Frames f = write_frames("accum_bad", 1, 4, 3, 3);
  const std::string d = f.dir;
  write_image(d + "/big.png", Image(5, 3, 3, 0.5f));
  std::ofstream(d + "/junk.png") << "this is not a PNG file\n";
  const std::string a = "accum:0.5:" + d + "/f0.png";
  struct Case {
    std::string args, must_name;
  };
  const Case cases[] = {
      {"accum clear:0 " + a + " accum:0.5:" + d + "/big.png return:1:" + d + "/o.png", "op 3"},  // size mismatch
      {"accum " + a + " accum:0.5:" + d + "/missing.png", "op 2"},
      {"accum " + a + " load:1:" + d + "/junk.png", "op 2"},
      {"accum " + a + " accum:abc:" + d + "/f0.png", "op 2"},
      {"accum " + a + " accum:0.5", "op 2"},
      {"accum " + a + " frobnicate:1", "op 2"},
      {"accum " + a + " clear", "op 2"},
      {"accum " + a + " mult:nan", "op 2"},
      {"accum " + a + " return:1:", "op 2"},
      {"accum --accum fp8 " + a, "--accum"},
      {"accum --color unorm16 " + a, "--color"},
      {"accum --overflow clamp " + a, "--overflow"},
      {"accum --channels 5 " + a, "--channels"},
      {"accum clear:0 return:1:" + d + "/o.png", "input image"},
  };
  for (const Case& c : cases) {
    const auto r = run_cli(c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.err;
    EXPECT_EQ(lines(r.err), 1) << c.args << "\n" << r.err;
    EXPECT_NE(r.err.find(c.must_name), std::string::npos) << c.args << "\n" << r.err;
  }
  EXPECT_FALSE(std::ifstream(d + "/o.png").good()) << "a failed command wrote its output";
}

// Issue 12 #14: a finite value beyond float range is out of range (not "not a
// finite number"), and a 300-digit value is not echoed whole.
TEST(AccumCommand, ValueMessagesSayWhatIsWrong) {
  const Frames f = write_frames("accum_values", 1, 2, 2, 1);
  const std::string a = "accum:0.5:" + f.dir + "/f0.png";
  // A tenth of a percent past FLT_MAX: a finite double, no float.
  char past[64];
  std::snprintf(past, sizeof past, "%.9g", double(std::numeric_limits<float>::max()) * 1.001);
  for (const std::string& v : {std::string(past), std::string("-").append(past), std::string("3.5e38"), std::string("1e300")}) {
    const auto r = run_cli("accum " + a + " mult:" + v);
    EXPECT_EQ(r.status, 2) << v << "\n" << r.err;
    EXPECT_NE(r.err.find("beyond float range"), std::string::npos) << v << "\n" << r.err;
    EXPECT_EQ(r.err.find("not a finite number"), std::string::npos) << v << "\n" << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
  }
  for (const std::string v : {"nan", "inf", "1e400", "x"}) {
    const auto r = run_cli("accum " + a + " add:" + v);
    EXPECT_EQ(r.status, 2) << v << "\n" << r.err;
    EXPECT_NE(r.err.find("not a finite number"), std::string::npos) << v << "\n" << r.err;
  }
  const std::string digits(300, '7');
  for (const std::string& op : {"mult:" + digits, "add:1" + digits + "x", digits + ":1"}) {
    const auto r = run_cli("accum " + a + " " + op);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_LT(r.err.size(), 300u) << r.err;
    EXPECT_NE(r.err.find("characters)"), std::string::npos) << r.err;
  }
  // FLT_MAX itself is a float.
  const auto ok = run_cli("accum " + a + " mult:3.4028234e38 return:1:" + f.dir + "/o.exr");
  EXPECT_EQ(ok.status, 0) << ok.err;
}

// Issue 12 #14: OpenImageIO's multi-line error for a truncated PNG once cut
// our line at its first newline, leaving "(..." unclosed. (libpng itself
// still prints its own "libpng error:" line before it.)
// A truncated input is refused with exactly one line, ours, naming the op
// and the file and closing its parenthesis: PNG (libpng once printed a line
// of its own before ours), EXR and TIFF (whose missing strips once read as
// black without a word), cut at 90% and 30%.
TEST(AccumCommand, TruncatedImageIsRefusedWithOneLine) {
  const Frames f = write_frames("accum_truncated", 1, 64, 64, 3);
  const Image img = read_image(f.dir + "/f0.png");
  write_image(f.dir + "/f0.exr", img);
  write_image(f.dir + "/f0.tif", img);
  for (const char* ext : {".png", ".exr", ".tif"}) {
    const std::string whole = testing::slurp(f.dir + "/f0" + ext);
    ASSERT_GT(whole.size(), 600u) << ext;
    for (double part : {0.9, 0.3}) {
      const std::string cut = f.dir + "/cut" + ext;
      std::ofstream(cut, std::ios::binary | std::ios::trunc)
          << whole.substr(0, static_cast<std::size_t>(double(whole.size()) * part));
      const std::string what = std::string(ext) + " cut to " + std::to_string(part);
      // Both ops read through read_image: one of each.
      for (const std::string op : {std::string(ext) == ".png" ? "load:1:" : "accum:0.5:"}) {
        const auto r = run_cli("accum clear:0 " + op + cut + " return:1:" + f.dir + "/o.exr");
        EXPECT_EQ(r.status, 2) << what << ": " << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << what << ": " << r.err;
        EXPECT_EQ(r.err.rfind("accumcl: op 2 ", 0), 0u) << what << ": " << r.err;
        EXPECT_NE(r.err.find("cut" + std::string(ext)), std::string::npos) << r.err;
        const std::string line = r.err.substr(0, r.err.size() - 1);
        EXPECT_EQ(std::count(line.begin(), line.end(), '('), std::count(line.begin(), line.end(), ')')) << r.err;
        EXPECT_FALSE(std::ifstream(f.dir + "/o.exr").good()) << what;
      }
    }
  }
  // The PNG's says where it ends.
  const std::string png = testing::slurp(f.dir + "/f0.png");
  std::ofstream(f.dir + "/cut.png", std::ios::binary | std::ios::trunc) << png.substr(0, png.size() - 5);
  const auto r = run_cli("accum load:1:" + f.dir + "/cut.png return:1:" + f.dir + "/o.exr");
  EXPECT_NE(r.err.find("truncated PNG"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

// A PNG whose bytes changed after it was written (one bit flipped in a
// critical chunk: its type, its data at the start, middle and end, or its
// CRC) is refused with one line, ours, naming the chunk; libpng would print
// a line of its own beside it. A flipped bit in an ancillary chunk is what
// libpng drops with a warning: the pixels read as before.
TEST(AccumCommand, CorruptPngIsRefusedWithOneLine) {
  const Frames f = write_frames("accum_corrupt", 1, 64, 64, 3);
  const std::string whole = testing::slurp(f.dir + "/f0.png");
  // The chunks (offset, data length, type), by the PNG specification's layout.
  struct Chunk { std::size_t at, length; std::string type; };
  std::vector<Chunk> chunks;
  for (std::size_t at = 8; at + 8 <= whole.size();) {
    const auto b = [&](std::size_t i) { return static_cast<std::size_t>(static_cast<unsigned char>(whole[at + i])); };
    const std::size_t length = (b(0) << 24) | (b(1) << 16) | (b(2) << 8) | b(3);
    chunks.push_back({at, length, whole.substr(at + 4, 4)});
    at += 12 + length;
  }
  ASSERT_FALSE(chunks.empty());
  ASSERT_EQ(chunks.back().type, "IEND");
  const auto flipped = [&](std::size_t byte) {
    std::string bad = whole;
    bad[byte] = static_cast<char>(bad[byte] ^ 0x10);
    const std::string path = f.dir + "/bad.png";
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bad;
    return run_cli("accum load:1:" + path + " return:1:" + f.dir + "/o.exr");
  };
  int critical = 0, ancillary = 0;
  for (const Chunk& c : chunks) {
    if (c.type == "IEND") continue;
    std::vector<std::size_t> bytes = {c.at + 8 + c.length};  // the CRC's first byte
    if (c.length > 0) bytes.insert(bytes.end(), {c.at + 8, c.at + 8 + c.length / 2, c.at + 8 + c.length - 1});
    const bool is_critical = std::isupper(static_cast<unsigned char>(c.type[0]));
    if (is_critical) bytes.push_back(c.at + 5);  // the type
    for (std::size_t byte : bytes) {
      const std::string what = c.type + " byte " + std::to_string(byte);
      const auto r = flipped(byte);
      if (is_critical) {
        ++critical;
        EXPECT_EQ(r.status, 2) << what << ": " << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << what << ": " << r.err;
        EXPECT_NE(r.err.find("bad.png"), std::string::npos) << what << ": " << r.err;
        EXPECT_NE(r.err.find("fails its CRC check"), std::string::npos) << what << ": " << r.err;
        EXPECT_FALSE(std::ifstream(f.dir + "/o.exr").good()) << what;
      } else {
        ++ancillary;
        EXPECT_EQ(r.status, 0) << what << ": " << r.err;
        EXPECT_TRUE(r.err.empty()) << what << ": " << r.err;
        EXPECT_EQ(read_image(f.dir + "/o.exr").pixels, read_image(f.dir + "/f0.png").pixels) << what;
      }
      std::remove((f.dir + "/o.exr").c_str());
    }
  }
  EXPECT_GE(critical, 8);   // IHDR and IDAT at least
  EXPECT_GE(ancillary, 4);  // OpenImageIO writes an oFFs chunk: its data's 3 bytes and its CRC
}

}  // namespace
}  // namespace accumcl
