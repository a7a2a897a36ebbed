// The fast decoders behind read_image_into (issue 30): PNG through libspng
// and EXR through OpenEXR's own API give the pixels OpenImageIO's read gives,
// bit for bit, and the values the files were written with (the definition:
// the samples this test encodes itself), on a corpus the test writes: PNG of
// every colour type and bit depth the format allows, palettes, tRNS chunks,
// Adam7 interlacing, every filter type, gAMA/sBIT/tEXt chunks (read as if
// absent, as OpenImageIO does); EXR of half and float RGB, RGBA and one
// channel, scanline and tiled, every compression, an offset data window, and
// the layouts the fast reader leaves to OpenImageIO. Bad PNG frames in a
// resample (cut short, a changed byte) are still refused with one line.
#include "accumcl/error.hpp"
#include "accumcl/image_io.hpp"
#include "cli_runner.hpp"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfOutputFile.h>
#include <ImfTiledOutputFile.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

namespace accumcl {
namespace {

using testing::run_cli;
using testing::temp_dir;

// --- a PNG encoder of the test's own (the PNG specification, ISO/IEC 15948) ---

std::uint32_t lcg(std::uint32_t& s) {
  s = s * 1664525u + 1013904223u;
  return s >> 8;
}

void put32(std::string& out, std::uint32_t v) {
  for (int k = 3; k >= 0; --k) out += static_cast<char>((v >> (8 * k)) & 0xff);
}

void chunk(std::string& out, const std::string& type, const std::string& data) {
  put32(out, static_cast<std::uint32_t>(data.size()));
  const std::string td = type + data;
  out += td;
  put32(out, static_cast<std::uint32_t>(
                 crc32(0L, reinterpret_cast<const Bytef*>(td.data()), static_cast<uInt>(td.size()))));
}

struct Png {
  int width = 0, height = 0, depth = 8, type = 0;  // colour type 0, 2, 3, 4, 6
  bool interlace = false;
  std::vector<std::uint16_t> samples;  // per pixel, per channel of the type (palette: the index)
  std::vector<std::uint8_t> palette;   // RGB triples
  bool has_trns = false;
  std::vector<std::uint8_t> trns_alpha;  // palette: per entry (may be shorter)
  std::uint16_t key[3] = {0, 0, 0};      // grey (key[0]) or RGB colour key
  bool gama = false, sbit = false, text = false;

  int channels() const { return type == 0 ? 1 : type == 2 ? 3 : type == 3 ? 1 : type == 4 ? 2 : 4; }
};

// Serialises the samples of a pass's rows (`xs` x `ys` pixels from x0, y0 by
// dx, dy) with filter types cycling through 0..4 row by row.
void encode_pass(const Png& p, int x0, int y0, int dx, int dy, std::string& raw) {
  const int cols = p.width > x0 ? (p.width - x0 + dx - 1) / dx : 0;
  const int rows = p.height > y0 ? (p.height - y0 + dy - 1) / dy : 0;
  if (cols == 0 || rows == 0) return;
  const int c = p.channels();
  const std::size_t row_bytes = (static_cast<std::size_t>(cols) * c * p.depth + 7) / 8;
  const std::size_t bpp = std::max<std::size_t>(1, static_cast<std::size_t>(c) * p.depth / 8);
  std::vector<std::uint8_t> prev(row_bytes, 0), cur(row_bytes);
  for (int r = 0; r < rows; ++r) {
    std::fill(cur.begin(), cur.end(), 0);
    const int y = y0 + r * dy;
    std::size_t bit = 0;
    for (int i = 0; i < cols; ++i) {
      const int x = x0 + i * dx;
      for (int k = 0; k < c; ++k) {
        const std::uint16_t v = p.samples[(static_cast<std::size_t>(y) * p.width + x) * c + k];
        if (p.depth == 16) {
          cur[bit / 8] = static_cast<std::uint8_t>(v >> 8);
          cur[bit / 8 + 1] = static_cast<std::uint8_t>(v & 0xff);
        } else if (p.depth == 8) {
          cur[bit / 8] = static_cast<std::uint8_t>(v);
        } else {
          cur[bit / 8] |= static_cast<std::uint8_t>(v << (8 - p.depth - bit % 8));
        }
        bit += static_cast<std::size_t>(p.depth);
      }
    }
    const int filter = (r + x0 + y0) % 5;
    raw += static_cast<char>(filter);
    for (std::size_t i = 0; i < row_bytes; ++i) {
      const int a = i >= bpp ? cur[i - bpp] : 0, b = prev[i], cc = i >= bpp ? prev[i - bpp] : 0;
      int pred = 0;
      if (filter == 1) pred = a;
      if (filter == 2) pred = b;
      if (filter == 3) pred = (a + b) / 2;
      if (filter == 4) {
        const int pa = std::abs(b - cc), pb = std::abs(a - cc), pc = std::abs(a + b - 2 * cc);
        pred = pa <= pb && pa <= pc ? a : pb <= pc ? b : cc;
      }
      raw += static_cast<char>((cur[i] - pred) & 0xff);
    }
    prev = cur;
  }
}

std::string encode(const Png& p) {
  std::string out("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  put32(ihdr, static_cast<std::uint32_t>(p.width));
  put32(ihdr, static_cast<std::uint32_t>(p.height));
  ihdr += static_cast<char>(p.depth);
  ihdr += static_cast<char>(p.type);
  ihdr += std::string(2, '\0');
  ihdr += static_cast<char>(p.interlace ? 1 : 0);
  chunk(out, "IHDR", ihdr);
  if (p.gama) {
    std::string g;
    put32(g, 45455);  // 1/2.2
    chunk(out, "gAMA", g);
  }
  if (p.sbit) chunk(out, "sBIT", std::string(static_cast<std::size_t>(p.type == 3 ? 3 : p.channels()), '\x05'));
  if (p.text) chunk(out, "tEXt", std::string("Comment\0a test file", 19));
  if (p.type == 3) chunk(out, "PLTE", std::string(p.palette.begin(), p.palette.end()));
  if (p.has_trns) {
    std::string t;
    if (p.type == 3) {
      t.assign(p.trns_alpha.begin(), p.trns_alpha.end());
    } else {
      for (int k = 0; k < (p.type == 0 ? 1 : 3); ++k) {
        t += static_cast<char>(p.key[k] >> 8);
        t += static_cast<char>(p.key[k] & 0xff);
      }
    }
    chunk(out, "tRNS", t);
  }
  std::string raw;
  if (p.interlace) {
    static const int kAdam7[7][4] = {{0, 0, 8, 8}, {4, 0, 8, 8}, {0, 4, 4, 8}, {2, 0, 4, 4},
                                     {0, 2, 2, 4}, {1, 0, 2, 2}, {0, 1, 1, 2}};
    for (const auto& a : kAdam7) encode_pass(p, a[0], a[1], a[2], a[3], raw);
  } else {
    encode_pass(p, 0, 0, 1, 1, raw);
  }
  uLongf len = compressBound(static_cast<uLong>(raw.size()));
  std::string z(len, '\0');
  EXPECT_EQ(compress2(reinterpret_cast<Bytef*>(z.data()), &len, reinterpret_cast<const Bytef*>(raw.data()),
                      static_cast<uLong>(raw.size()), 6),
            Z_OK);
  z.resize(len);
  chunk(out, "IDAT", z);
  chunk(out, "IEND", "");
  return out;
}

Png make_png(int type, int depth, bool trns, bool interlace, int w, int h, std::uint32_t seed) {
  Png p;
  p.width = w;
  p.height = h;
  p.type = type;
  p.depth = depth;
  p.interlace = interlace;
  p.has_trns = trns;
  const std::uint32_t top = (1u << depth) - 1;
  const int entries = type == 3 ? std::min<int>(1 << depth, 7) : 0;
  for (int e = 0; e < entries; ++e)
    for (int k = 0; k < 3; ++k) p.palette.push_back(static_cast<std::uint8_t>(lcg(seed)));
  if (type == 3 && trns)
    for (int e = 0; e < std::max(1, entries - 2); ++e) p.trns_alpha.push_back(static_cast<std::uint8_t>(lcg(seed)));
  const int c = p.channels();
  p.samples.resize(static_cast<std::size_t>(w) * h * c);
  for (auto& s : p.samples) s = static_cast<std::uint16_t>(type == 3 ? lcg(seed) % entries : lcg(seed) % (top + 1));
  if (trns && type != 3) {
    // The key is the first pixel's colour, and a few more pixels get it.
    for (int k = 0; k < c; ++k) p.key[k] = p.samples[static_cast<std::size_t>(k)];
    for (std::size_t i = 0; i < static_cast<std::size_t>(w) * h; i += 5)
      for (int k = 0; k < c; ++k) p.samples[i * c + k] = p.key[k];
  }
  return p;
}

// What read_image_into gives, from the definition: the channels OpenImageIO
// reports (palette as RGB, tRNS as alpha), bytes for depths up to 8 (1, 2
// and 4 bits scaled to 0..255), k / 65535 for 16 (as floats).
struct Expected {
  int channels = 0;
  std::vector<std::uint8_t> bytes;
  std::vector<double> values;  // 16 bits
};

Expected expected_of(const Png& p) {
  Expected e;
  const int c = p.channels();
  const bool alpha = p.has_trns;
  e.channels = (p.type == 3 ? 3 : c) + (alpha ? 1 : 0);
  const std::size_t pixels = static_cast<std::size_t>(p.width) * p.height;
  const std::uint32_t top = (1u << p.depth) - 1;
  for (std::size_t i = 0; i < pixels; ++i) {
    std::vector<std::uint32_t> v;  // at 8 or 16 bits
    std::uint32_t a = 0;
    if (p.type == 3) {
      const std::uint16_t idx = p.samples[i];
      for (int k = 0; k < 3; ++k) v.push_back(p.palette[idx * 3u + k]);
      a = idx < p.trns_alpha.size() ? p.trns_alpha[idx] : 255;
    } else {
      bool key = true;
      for (int k = 0; k < c; ++k) {
        const std::uint16_t s = p.samples[i * c + k];
        key = key && s == p.key[k];
        v.push_back(p.depth < 8 ? s * (255 / top) : s);
      }
      a = key ? 0 : (p.depth == 16 ? 65535 : 255);
    }
    if (alpha) v.push_back(a);
    for (std::uint32_t x : v) {
      if (p.depth == 16) e.values.push_back(x / 65535.0);
      else e.bytes.push_back(static_cast<std::uint8_t>(x));
    }
  }
  return e;
}

// The first elements, for a failure's message.
std::string head(const std::vector<unsigned char>& b) {
  std::string out;
  for (std::size_t i = 0; i < std::min<std::size_t>(b.size(), 12); ++i) out += std::to_string(b[i]) + " ";
  return out;
}
std::string head(const std::vector<std::uint8_t>& b, int) { return head(std::vector<unsigned char>(b.begin(), b.end())); }

struct Read {
  ImageSpec spec;
  std::vector<unsigned char> bytes;
};

Read read_via(const std::string& path, ImageDecoder via) {
  Read r;
  r.spec = read_image_into(
      path,
      [&](const ImageSpec&, std::size_t n) {
        r.bytes.assign(n, 0xcd);
        return static_cast<void*>(r.bytes.data());
      },
      via);
  return r;
}

std::string png_name(const Png& p) {
  return "t" + std::to_string(p.type) + "_d" + std::to_string(p.depth) + (p.has_trns ? "_trns" : "") +
         (p.interlace ? "_adam7" : "") + (p.gama ? "_gama" : "") + (p.sbit ? "_sbit" : "") + "_" +
         std::to_string(p.width) + "x" + std::to_string(p.height) + ".png";
}

TEST(ImageDecode, PngCorpusEqualsOpenImageIOAndTheDefinition) {
  const std::string dir = temp_dir("image_decode_png");
  struct Kind {
    int type;
    std::vector<int> depths;
    bool trns;
  };
  const std::vector<Kind> kinds = {{0, {1, 2, 4, 8, 16}, true}, {2, {8, 16}, true}, {3, {1, 2, 4, 8}, true},
                                   {4, {8, 16}, false},         {6, {8, 16}, false}};
  std::uint32_t seed = 12345;
  int files = 0;
  for (const Kind& k : kinds)
    for (int depth : k.depths)
      for (bool trns : {false, true}) {
        if (trns && !k.trns) continue;
        for (bool interlace : {false, true})
          for (const auto& [w, h] : std::vector<std::pair<int, int>>{{37, 23}, {3, 1}, {1, 9}}) {
            Png p = make_png(k.type, depth, trns, interlace, w, h, seed++);
            p.gama = files % 3 == 0;  // read as if absent
            p.sbit = files % 4 == 1;
            p.text = files % 2 == 1;
            const std::string path = dir + "/" + png_name(p);
            std::ofstream(path, std::ios::binary | std::ios::trunc) << encode(p);
            ++files;
            SCOPED_TRACE(path);
            const Read fast = read_via(path, ImageDecoder::Fastest);
            const Read oiio = read_via(path, ImageDecoder::OpenImageIO);
            const Expected e = expected_of(p);
            EXPECT_EQ(fast.spec.width, w);
            EXPECT_EQ(fast.spec.height, h);
            EXPECT_EQ(fast.spec.channels, e.channels);
            EXPECT_EQ(oiio.spec.channels, e.channels);
            EXPECT_EQ(fast.spec.bits, oiio.spec.bits);
            EXPECT_EQ(fast.spec.is_float, oiio.spec.is_float);
            EXPECT_EQ(fast.spec.is_float, depth == 16);
            ASSERT_EQ(fast.bytes.size(), oiio.bytes.size());
            EXPECT_TRUE(fast.bytes == oiio.bytes) << "differs from OpenImageIO's read: " << head(fast.bytes) << "/ "
                                                  << head(oiio.bytes);
            if (depth == 16) {
              ASSERT_EQ(fast.bytes.size(), e.values.size() * sizeof(float));
              std::vector<float> f(e.values.size());
              std::memcpy(f.data(), fast.bytes.data(), fast.bytes.size());
              for (std::size_t i = 0; i < f.size(); ++i) ASSERT_NEAR(f[i], e.values[i], 1e-7) << "element " << i;
            } else {
              EXPECT_TRUE(fast.bytes == e.bytes) << "differs from the samples written: " << head(e.bytes, 0);
            }
            // The header alone, as resample reads every frame's first.
            const ImageSpec spec = read_image_spec(path);
            EXPECT_EQ(spec.width, w);
            EXPECT_EQ(spec.height, h);
            EXPECT_EQ(spec.channels, e.channels);
            EXPECT_EQ(spec.bits, depth == 16 ? 16 : 8);
            EXPECT_FALSE(spec.is_float);
          }
      }
  EXPECT_EQ(files, 3 * 2 * (5 * 2 + 2 * 2 + 4 * 2 + 2 + 2));
}

// A larger frame of the kind resample reads (8-bit RGB, every filter type):
// the same bytes through both readers, and the same floats through read_image.
TEST(ImageDecode, WrittenFrameEqualsOpenImageIO) {
  const std::string dir = temp_dir("image_decode_frame");
  Image img(301, 157, 3);
  std::uint32_t seed = 7;
  for (float& v : img.pixels) v = static_cast<float>(lcg(seed) % 256) / 255.0f;
  for (int level : {0, 1, 9}) {
    WriteOptions o;
    o.png_level = level;
    const std::string path = dir + "/f" + std::to_string(level) + ".png";
    write_image(path, img, o);
    const Read fast = read_via(path, ImageDecoder::Fastest), oiio = read_via(path, ImageDecoder::OpenImageIO);
    EXPECT_TRUE(fast.bytes == oiio.bytes) << path;
    ASSERT_EQ(fast.bytes.size(), img.pixels.size());
    for (std::size_t i = 0; i < fast.bytes.size(); ++i)
      ASSERT_EQ(fast.bytes[i], quantize_unorm8(img.pixels[i])) << path << " element " << i;
  }
}

// --- EXR ----------------------------------------------------------------------------

struct Exr {
  std::vector<std::string> names;  // as written
  Imf::PixelType type = Imf::FLOAT;
  Imf::Compression compression = Imf::ZIP_COMPRESSION;
  bool tiled = false;
  Imath::Box2i window{Imath::V2i(0, 0), Imath::V2i(36, 28)};
};

// Writes `values` (per pixel, per name in order) as `e` says; returns them as
// the file holds them (rounded to half for half channels).
std::vector<float> write_exr(const std::string& path, const Exr& e, std::uint32_t seed) {
  const int w = e.window.max.x - e.window.min.x + 1, h = e.window.max.y - e.window.min.y + 1;
  const std::size_t c = e.names.size(), n = static_cast<std::size_t>(w) * h * c;
  std::vector<float> values(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint32_t r = lcg(seed);
    float v = static_cast<float>(static_cast<int>(r % 20001) - 10000) / 997.0f;
    if (i % 97 == 3) v = 1e-6f;  // a half denormal
    if (i % 101 == 5) v = -0.0f;
    values[i] = v;
  }
  std::vector<half> halves(n);
  for (std::size_t i = 0; i < n; ++i) {
    halves[i] = half(values[i]);
    if (e.type == Imf::HALF) values[i] = static_cast<float>(halves[i]);
  }
  Imf::Header header(e.window, e.window);
  header.compression() = e.compression;
  for (const std::string& name : e.names) header.channels().insert(name, Imf::Channel(e.type));
  Imf::FrameBuffer fb;
  const std::size_t es = e.type == Imf::HALF ? sizeof(half) : sizeof(float);
  char* base = e.type == Imf::HALF ? reinterpret_cast<char*>(halves.data()) : reinterpret_cast<char*>(values.data());
  for (std::size_t k = 0; k < c; ++k)
    fb.insert(e.names[k], Imf::Slice::Make(e.type, base + k * es, e.window, c * es, c * es * static_cast<std::size_t>(w)));
  if (e.tiled) {
    header.setTileDescription(Imf::TileDescription(16, 8, Imf::ONE_LEVEL));
    Imf::TiledOutputFile out(path.c_str(), header);
    out.setFrameBuffer(fb);
    out.writeTiles(0, out.numXTiles() - 1, 0, out.numYTiles() - 1);
  } else {
    Imf::OutputFile out(path.c_str(), header);
    out.setFrameBuffer(fb);
    out.writePixels(h);
  }
  return values;
}

TEST(ImageDecode, ExrCorpusEqualsOpenImageIOAndTheValuesWritten) {
  const std::string dir = temp_dir("image_decode_exr");
  std::uint32_t seed = 99;
  int files = 0;
  for (const std::vector<std::string>& names :
       {std::vector<std::string>{"R", "G", "B"}, {"R", "G", "B", "A"}, {"Y"}})
    for (Imf::PixelType type : {Imf::HALF, Imf::FLOAT})
      for (Imf::Compression comp : {Imf::NO_COMPRESSION, Imf::RLE_COMPRESSION, Imf::ZIPS_COMPRESSION,
                                    Imf::ZIP_COMPRESSION, Imf::PIZ_COMPRESSION, Imf::PXR24_COMPRESSION,
                                    Imf::B44_COMPRESSION, Imf::B44A_COMPRESSION, Imf::DWAA_COMPRESSION,
                                    Imf::DWAB_COMPRESSION})
        for (bool tiled : {false, true}) {
          Exr e;
          e.names = names;
          e.type = type;
          e.compression = comp;
          e.tiled = tiled;
          if (files % 3 == 1) e.window = Imath::Box2i(Imath::V2i(3, -2), Imath::V2i(41, 30));
          const std::string path = dir + "/e" + std::to_string(files++) + ".exr";
          SCOPED_TRACE(path + " channels " + std::to_string(names.size()) + (type == Imf::HALF ? " half" : " float") +
                       " compression " + std::to_string(comp) + (tiled ? " tiled" : " scanline"));
          const std::vector<float> values = write_exr(path, e, seed++);
          // The lossy B44, B44A, DWAA and DWAB go to OpenImageIO, which
          // refuses some of them (DWAA float): read as it reads them, or refused as it refuses them.
          if (comp > Imf::PXR24_COMPRESSION) {
            std::string fast_error, oiio_error;
            Read fast, oiio;
            try {
              fast = read_via(path, ImageDecoder::Fastest);
            } catch (const InputError& x) {
              fast_error = x.what();
            }
            try {
              oiio = read_via(path, ImageDecoder::OpenImageIO);
            } catch (const InputError& x) {
              oiio_error = x.what();
            }
            EXPECT_EQ(fast_error, oiio_error);
            EXPECT_TRUE(fast.bytes == oiio.bytes) << "differs from OpenImageIO's read";
            continue;
          }
          const Read fast = read_via(path, ImageDecoder::Fastest), oiio = read_via(path, ImageDecoder::OpenImageIO);
          EXPECT_EQ(fast.spec.width, e.window.max.x - e.window.min.x + 1);
          EXPECT_EQ(fast.spec.height, e.window.max.y - e.window.min.y + 1);
          EXPECT_EQ(fast.spec.channels, static_cast<int>(names.size()));
          EXPECT_EQ(oiio.spec.channels, fast.spec.channels);
          EXPECT_TRUE(fast.spec.is_float);
          EXPECT_TRUE(fast.bytes == oiio.bytes) << "differs from OpenImageIO's read";
          // Lossless compressions: the values written, in the same order.
          if (comp <= Imf::PIZ_COMPRESSION) {
            ASSERT_EQ(fast.bytes.size(), values.size() * sizeof(float));
            EXPECT_EQ(std::memcmp(fast.bytes.data(), values.data(), fast.bytes.size()), 0)
                << "differs from the values written";
          }
        }
  EXPECT_EQ(files, 3 * 2 * 10 * 2);
}

// The layouts the fast reader leaves to OpenImageIO (its channel order for
// them is its own): read as OpenImageIO reads them.
TEST(ImageDecode, OtherExrLayoutsReadAsOpenImageIOReadsThem) {
  const std::string dir = temp_dir("image_decode_exr_other");
  std::uint32_t seed = 5;
  int k = 0;
  for (const std::vector<std::string>& names : {std::vector<std::string>{"Y", "A"}, {"R", "G"},
                                               {"R", "G", "B", "Z"}, {"diffuse.R", "diffuse.G", "diffuse.B"}}) {
    Exr e;
    e.names = names;
    const std::string path = dir + "/o" + std::to_string(k++) + ".exr";
    write_exr(path, e, seed++);
    const Read fast = read_via(path, ImageDecoder::Fastest), oiio = read_via(path, ImageDecoder::OpenImageIO);
    EXPECT_EQ(fast.spec.channels, static_cast<int>(names.size())) << path;
    EXPECT_TRUE(fast.bytes == oiio.bytes) << path;
  }
}

// OpenEXR's pool size changes the threads, not the floats.
TEST(ImageDecode, ExrThreadsDoNotChangeThePixels) {
  const std::string dir = temp_dir("image_decode_exr_threads");
  Exr e;
  e.names = {"R", "G", "B"};
  e.window = Imath::Box2i(Imath::V2i(0, 0), Imath::V2i(200, 150));
  const std::vector<float> values = write_exr(dir + "/t.exr", e, 3);
  for (int threads : {0, 1, 3, 0}) {
    set_exr_decode_threads(threads);
    const Read fast = read_via(dir + "/t.exr", ImageDecoder::Fastest);
    ASSERT_EQ(fast.bytes.size(), values.size() * sizeof(float));
    EXPECT_EQ(std::memcmp(fast.bytes.data(), values.data(), fast.bytes.size()), 0) << threads << " threads";
  }
}

// --- bad PNG frames in a resample: one line each --------------------------------------

// A PNG input cut short (its IEND chunk: the header read finds nothing
// wrong, the pixel read does) and one with a changed byte in its IDAT data
// (the header read stops before IDAT): the resample fails with one line,
// ours, naming the file and what is wrong.
TEST(ImageDecode, BadPngFramesInAResampleAreOneLine) {
  for (const std::string what : {"cut", "flipped"}) {
    SCOPED_TRACE(what);
    const std::string dir = temp_dir("image_decode_bad_" + what);
    for (int j = 0; j < 6; ++j) {
      Image img(16, 8, 3);
      for (std::size_t i = 0; i < img.pixels.size(); ++i) img.pixels[i] = static_cast<float>((i + j) % 7) / 6.0f;
      write_image(frame_path(dir + "/in.####.png", j), img);
    }
    const std::string bad = frame_path(dir + "/in.####.png", 3);
    std::string bytes = testing::slurp(bad);
    if (what == "cut") {
      bytes.resize(bytes.size() - 5);
    } else {
      const std::size_t idat = bytes.find("IDAT");
      ASSERT_NE(idat, std::string::npos);
      bytes[idat + 6] = static_cast<char>(bytes[idat + 6] ^ 0x10);
    }
    std::ofstream(bad, std::ios::binary | std::ios::trunc) << bytes;
    const auto r = run_cli("resample --in '" + dir + "/in.####.png' --in-rate 6 --out '" + dir +
                           "/out.####.png' --out-rate 1 --filter box --quiet");
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(bad), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(what == "cut" ? "truncated PNG" : "fails its CRC check"), std::string::npos) << r.err;
  }
}

}  // namespace
}  // namespace accumcl
