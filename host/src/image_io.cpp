#include "accumcl/image_io.hpp"

#include "accumcl/error.hpp"
#include "accumcl/output_file.hpp"

#include <zlib.h>

#include <OpenImageIO/filesystem.h>
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <optional>
#include <string_view>

namespace accumcl {
namespace fs = std::filesystem;

namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

bool is_float_format(const std::string& ext) {
  return ext == ".exr" || ext == ".tif" || ext == ".tiff" || ext == ".hdr" || ext == ".pfm";
}

// OpenImageIO's errors may end in a newline or hold several lines; the
// command prints the first line of a message, which cut "(...)" open.
std::string one_line(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '\r') continue;
    if (c == '\n') out += "; ";
    else out += c;
  }
  while (!out.empty() && (out.back() == ' ' || out.back() == ';')) out.pop_back();
  return out;
}

bool is_8bit_ext(const std::string& ext) {
  return ext == ".png" || ext == ".ppm" || ext == ".pgm" || ext == ".pnm" || ext == ".jpg" ||
         ext == ".jpeg" || ext == ".bmp" || ext == ".tga";
}

// libpng reports a damaged file twice: to OpenImageIO's error handler,
// which returns (OpenImageIO 2.4, png_pvt.h rderr_handler), and then from
// its own default handler, which prints "libpng error: ..." on stderr
// itself, a second line beside ours that no OpenImageIO setting silences.
// So the damage a file can take after it was written is found here first,
// without decoding: the chunk structure (8-byte signature, then chunks of a
// 4-byte big-endian length, a 4-byte type, the data and a 4-byte CRC-32 of
// type and data, the last one IEND) against the file's length, which finds
// a truncated file (an interrupted copy or download), and the CRC of every
// critical chunk (IHDR, PLTE, IDAT, IEND: an upper-case first letter), which
// finds changed bytes (bit rot, a bad copy). libpng itself only warns about
// an ancillary chunk's bad CRC and drops the chunk, so those are left to it.
// Opening a file reads its chunks up to the first IDAT, so a header read
// checks those (`pixels` false); a pixel read checks the whole file. What is
// wrong, or empty; empty too for a file that is not a PNG (by its
// signature), whatever its name. A file written wrong with valid CRCs (bad
// compressed data from a broken encoder) is still libpng's to find.
std::string png_damage(const std::string& path, bool pixels) {
  std::ifstream in(path, std::ios::binary);
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(path, ec);
  if (!in || ec) return "";  // OpenImageIO says what is wrong
  static constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  unsigned char signature[8];
  if (!in.read(reinterpret_cast<char*>(signature), 8) || !std::equal(signature, signature + 8, kSignature))
    return "";
  std::uintmax_t at = 8;
  std::string last = "the signature";
  std::vector<unsigned char> data;
  while (at + 8 <= size) {
    unsigned char head[8];
    in.seekg(static_cast<std::streamoff>(at));
    if (!in.read(reinterpret_cast<char*>(head), 8)) return "";
    const std::uintmax_t length = (std::uintmax_t(head[0]) << 24) | (std::uintmax_t(head[1]) << 16) |
                                  (std::uintmax_t(head[2]) << 8) | std::uintmax_t(head[3]);
    std::string type;
    for (int k = 4; k < 8; ++k) type += std::isalpha(head[k]) ? char(head[k]) : '?';
    if (at + 12 + length > size)
      return "truncated PNG: chunk " + type + " at byte " + std::to_string(at) + " needs " +
             std::to_string(12 + length) + " bytes, the file ends at byte " + std::to_string(size);
    if (!pixels && type == "IDAT") return "";
    if (std::isupper(head[4])) {
      data.resize(static_cast<std::size_t>(length) + 4);
      if (!in.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(data.size()))) return "";
      uLong crc = crc32(0L, head + 4, 4);
      crc = crc32_z(crc, data.data(), static_cast<z_size_t>(length));
      const unsigned char* c = data.data() + length;
      const uLong stored = (uLong(c[0]) << 24) | (uLong(c[1]) << 16) | (uLong(c[2]) << 8) | uLong(c[3]);
      if (crc != stored)
        return "corrupt PNG: chunk " + type + " at byte " + std::to_string(at) +
               " fails its CRC check: the file changed after it was written";
    }
    if (type == "IEND") return "";
    last = "chunk " + type;
    at += 12 + length;
  }
  return "truncated PNG: the file ends after " + last + " at byte " + std::to_string(size) +
         ", before its IEND chunk";
}

// For the readers below, before OpenImageIO opens the file: refuses a
// truncated or corrupt PNG (its header chunks only, unless `pixels`).
void check_not_damaged(const std::string& path, bool pixels) {
  if (const std::string why = png_damage(path, pixels); !why.empty())
    throw InputError(path + ": cannot read " + (pixels ? "pixels" : "image") + " (" + why + ")");
}

}  // namespace


std::uint8_t quantize_unorm8(float v) {
  if (!(v > 0.0f)) return 0;  // also maps NaN to 0
  if (v >= 1.0f) return 255;
  return static_cast<std::uint8_t>(std::floor(v * 255.0f + 0.5f));
}

float srgb_encode(float x) {
  if (x <= 0.0031308f) return 12.92f * x;
  return 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}

ImageSpec read_image_spec(const std::string& path) {
  if (!fs::exists(path)) throw InputError(path + ": no such file");
  check_not_damaged(path, false);
  auto in = OIIO::ImageInput::open(path);
  if (!in) throw InputError(path + ": cannot read image (" + one_line(OIIO::geterror()) + ")");
  const OIIO::ImageSpec& s = in->spec();
  ImageSpec out;
  out.width = s.width;
  out.height = s.height;
  out.channels = s.nchannels;
  out.bits = static_cast<int>(s.format.size() * 8);
  out.is_float = s.format.is_floating_point();
  in->close();
  return out;
}

Image read_image(const std::string& path) {
  if (!fs::exists(path)) throw InputError(path + ": no such file");
  // Keep stored values as they are (8-bit k -> k/255 in every channel): without
  // this, OIIO premultiplies the colour of PNGs with alpha on read.
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);
  check_not_damaged(path, true);
  auto in = OIIO::ImageInput::open(path, &config);
  if (!in) throw InputError(path + ": cannot read image (" + one_line(OIIO::geterror()) + ")");
  const OIIO::ImageSpec& s = in->spec();
  if (s.width <= 0 || s.height <= 0 || s.nchannels <= 0 || s.depth > 1)
    throw InputError(path + ": unsupported image layout");
  Image img(s.width, s.height, s.nchannels);
  if (s.format == OIIO::TypeDesc::UINT8) {
    // Read the bytes and convert here: about 20% faster for a 1024^2 PNG than
    // OIIO's converting read, and the same values (OIIO also computes k * (1/255.f)).
    std::vector<std::uint8_t> raw(img.pixels.size());
    if (!in->read_image(0, 0, 0, s.nchannels, OIIO::TypeDesc::UINT8, raw.data()) || in->has_error())
      throw InputError(path + ": cannot read pixels (" + one_line(in->geterror()) + ")");
    constexpr float kScale = 1.0f / 255.0f;
    for (std::size_t i = 0; i < raw.size(); ++i) img.pixels[i] = static_cast<float>(raw[i]) * kScale;
  } else if (!in->read_image(0, 0, 0, s.nchannels, OIIO::TypeDesc::FLOAT, img.pixels.data()) ||
             in->has_error()) {
    throw InputError(path + ": cannot read pixels (" + one_line(in->geterror()) + ")");
  }
  in->close();
  return img;
}

bool image_complete(const std::string& path, int width, int height, int channels) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return false;
  try {
    const Image img = read_image(path);
    return img.width == width && img.height == height && img.channels == channels;
  } catch (const InputError&) {
    return false;
  }
}

ImageSpec read_image_into(const std::string& path,
                          const std::function<void*(const ImageSpec&, std::size_t)>& dest) {
  // EXR through OpenEXR's core C library (OpenEXR >= 3.1; OpenImageIO calls it
  // experimental and leaves it off by default): the same pixels, bit for bit,
  // on every EXR layout checked (float/half, 1-4 channels, scanline/tiled,
  // zip/piz/rle), for about 25% less CPU per 1024^2 float frame
  // (docs/performance.md, "Resample"). A process-wide setting, made once.
  static std::once_flag core_once;
  std::call_once(core_once, [] { OIIO::attribute("openexr:core", 1); });
  if (!fs::exists(path)) throw InputError(path + ": no such file");
  OIIO::ImageSpec config;
  config.attribute("oiio:UnassociatedAlpha", 1);  // as read_image
  check_not_damaged(path, true);
  auto in = OIIO::ImageInput::open(path, &config);
  if (!in) throw InputError(path + ": cannot read image (" + one_line(OIIO::geterror()) + ")");
  const OIIO::ImageSpec& s = in->spec();
  if (s.width <= 0 || s.height <= 0 || s.nchannels <= 0 || s.depth > 1)
    throw InputError(path + ": unsupported image layout");
  ImageSpec out;
  out.width = s.width;
  out.height = s.height;
  out.channels = s.nchannels;
  const bool bytes = s.format == OIIO::TypeDesc::UINT8;
  out.bits = bytes ? 8 : 32;
  out.is_float = !bytes;
  const std::size_t n = static_cast<std::size_t>(s.width) * s.height * s.nchannels;
  void* data = dest(out, n * (bytes ? 1 : sizeof(float)));
  if (!in->read_image(0, 0, 0, s.nchannels, bytes ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::FLOAT,
                      data) ||
      in->has_error())
    throw InputError(path + ": cannot read pixels (" + one_line(in->geterror()) + ")");
  in->close();
  return out;
}

void check_exr_compression(const std::string& name) {
  static const char* const kLossless[] = {"none", "rle", "zips", "zip", "piz"};
  if (std::find(std::begin(kLossless), std::end(kLossless), name) == std::end(kLossless))
    throw InputError("--exr-compression: unknown compression '" + echo(name) +
                     "' (use none, rle, zips, zip or piz; all lossless)");
}

void check_image_extension(const std::string& path) {
  // A pattern's extension is what follows its frame number: "x.####" has
  // none (its names would end in ".0000", no extension the user wrote).
  std::string ext;
  if (has_frame_placeholder(path)) {
    const std::string after = frame_pattern_parts(path).second;
    const auto dot = after.find_last_of('.');
    if (dot != std::string::npos && after.find('/', dot) == std::string::npos) {
      ext = after.substr(dot);
      std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    }
  } else {
    ext = lower_extension(path);
  }
  const char* const kUse = "(use .exr, .tif, .png, .ppm, .pgm or .jpg)";
  if (ext.size() <= 1) throw InputError(path + ": no image extension " + kUse);  // "" or "."
  if (!is_8bit_ext(ext) && !is_float_format(ext))
    throw InputError(path + ": unknown image extension '" + ext + "' " + kUse);
}

void make_writable_directory(const std::string& dir, const std::string& name) {
  const fs::path d = dir.empty() ? fs::path(".") : fs::path(dir);
  std::error_code ec;
  fs::create_directories(d, ec);
  if (!fs::is_directory(d))
    throw InputError(name + ": cannot create the directory (" +
                     (ec ? ec.message() : std::string("a file of that name is in the way")) + ")");
  const fs::path probe = d / (".accumcl-write-test" + std::to_string(::getpid()));
  {
    std::ofstream t(probe);
    if (!t) throw InputError(name + ": the directory is not writable");
  }
  fs::remove(probe, ec);
}

namespace {

// The encoded bytes are written through a FILE* of write_encoded's own: a
// stdio buffer's last bytes fail only when flushed, so this proxy keeps the
// first failed write's errno and close_checked the flush's and the close's.
class CheckedFile final : public OIIO::Filesystem::IOFile {
 public:
  explicit CheckedFile(FILE* f) : IOFile(f, Write) {}
  size_t write(const void* buf, size_t size) override { return note(IOFile::write(buf, size), size); }
  size_t pwrite(const void* buf, size_t size, int64_t offset) override {
    return note(IOFile::pwrite(buf, size, offset), size);
  }
  int error_number = 0;

 private:
  size_t note(size_t written, size_t size) {
    if (written != size && error_number == 0) error_number = errno != 0 ? errno : EIO;
    return written;
  }
};

// Closes `file`, written through `proxy`: the first error of the writes,
// the flush and the close as an errno value, 0 when all went well.
int close_checked(FILE* file, const CheckedFile& proxy) {
  int e = proxy.error_number;
  errno = 0;
  if (std::fflush(file) != 0 && e == 0) e = errno != 0 ? errno : EIO;
  if (std::ferror(file) && e == 0) e = EIO;
  errno = 0;
  if (std::fclose(file) != 0 && e == 0) e = errno != 0 ? errno : EIO;
  return e;
}

}  // namespace

namespace {

// What write_image refuses before encoding: an unknown extension, an empty
// or inconsistent image, a NaN.
void check_writable(const std::string& path, const Image& image) {
  check_image_extension(path);
  if (image.width <= 0 || image.height <= 0 || image.channels <= 0 ||
      image.pixels.size() != static_cast<std::size_t>(image.width) * image.height * image.channels)
    throw IoError(path + ": refusing to write an empty or inconsistent image");
  for (float v : image.pixels)
    if (std::isnan(v)) throw IoError(path + ": refusing to write an image that holds NaN");
}

// The file's layout: 8-bit for the 8-bit formats, else float (half for an
// .exr with exr_half), and each encoder's settings.
OIIO::ImageSpec file_spec(const std::string& ext, const Image& image, const WriteOptions& options) {
  const bool eight = is_8bit_ext(ext);
  const bool half = ext == ".exr" && options.exr_half;
  OIIO::ImageSpec spec(image.width, image.height, image.channels,
                       eight ? OIIO::TypeDesc::UINT8 : half ? OIIO::TypeDesc::HALF : OIIO::TypeDesc::FLOAT);
  if (ext == ".exr")
    spec.attribute("compression",
                   options.exr_compression.empty() ? std::string(kDefaultExrCompression) : options.exr_compression);
  // The pixels are written as given; PNG would otherwise un-premultiply them.
  if (eight) spec.attribute("oiio:UnassociatedAlpha", 1);
  if (ext == ".png") spec.attribute("png:compressionLevel", std::clamp(options.png_level, 0, 9));
  return spec;
}

// Opens `out` on `target` and writes the pixels: quantised to 8 bits (after
// the transfer curve) for an 8-bit format, else the floats as given. The
// error, empty when all went well.
std::string encode_into(OIIO::ImageOutput& out, const std::string& target, const std::string& ext,
                        const Image& image, const WriteOptions& options) {
  const OIIO::ImageSpec spec = file_spec(ext, image, options);
  bool ok = out.open(target, spec);
  if (ok) {
    if (is_8bit_ext(ext)) {
      std::vector<std::uint8_t> q(image.pixels.size());
      for (std::size_t i = 0; i < q.size(); ++i) {
        float v = image.pixels[i];
        // Alpha (4th channel) is never transfer-encoded.
        const bool alpha = image.channels == 4 && i % 4 == 3;
        if (options.transfer == Transfer::Srgb && !alpha) v = srgb_encode(std::clamp(v, 0.0f, 1.0f));
        q[i] = quantize_unorm8(v);
      }
      ok = out.write_image(OIIO::TypeDesc::UINT8, q.data());
    } else {
      ok = out.write_image(OIIO::TypeDesc::FLOAT, image.pixels.data());
    }
  }
  std::string err = ok ? "" : one_line(out.geterror());
  if (!out.close() && ok) err = one_line(out.geterror());
  return err.empty() && !ok ? "unknown error" : err;
}

std::unique_ptr<OIIO::ImageOutput> create_output(const std::string& path, const std::string& name) {
  auto out = OIIO::ImageOutput::create(name);
  if (!out) throw IoError(path + ": no writer for this format (" + one_line(OIIO::geterror()) + ")");
  return out;
}

template <class I>
EncodedImage encode(const std::string& path, I&& image, const WriteOptions& options) {
  check_writable(path, image);
  const std::string ext = lower_extension(path);
  EncodedImage e;
  e.path = path;
  e.options = options;
  auto out = create_output(path, path);
  // Encoded into memory where the format takes an I/O proxy (PNG, EXR,
  // JPEG): the bytes are then written by write_encoded, checked write by
  // write. OpenImageIO's PNG writer does not report a failed write (a full
  // disk once left a truncated PNG under the final name, and exit status
  // 0), and libjpeg's error on a failed write ends the process (exit 1,
  // "Output file write error --- out of disk space?", the temporary file left
  // behind): neither sees a file.
  if ((ext == ".png" || ext == ".exr" || ext == ".jpg" || ext == ".jpeg") && out->supports("ioproxy")) {
    // Room for the raw pixels and a header: one allocation for an
    // uncompressed file, no copies as the vector grows.
    e.bytes.reserve(image.pixels.size() * (is_8bit_ext(ext) ? 1 : options.exr_half ? 2 : 4) + 4096);
    OIIO::Filesystem::IOVecOutput memory(e.bytes);
    out->set_ioproxy(&memory);
    // The name only picks the format: the bytes go to `memory`.
    const std::string err = encode_into(*out, path, ext, image, options);
    out.reset();  // its destructor may still write into `memory`
    if (!err.empty()) throw IoError(path + ": write failed (" + err + ")");
    e.in_memory = true;
  } else {
    e.image = std::forward<I>(image);
  }
  return e;
}

}  // namespace

EncodedImage encode_image(const std::string& path, const Image& image, const WriteOptions& options) {
  return encode(path, image, options);
}

EncodedImage encode_image(const std::string& path, Image&& image, const WriteOptions& options) {
  return encode(path, std::move(image), options);
}

void write_encoded(const EncodedImage& e) {
  const std::string& path = e.path;
  // A format encoded here that takes an I/O proxy (TIFF) writes through a
  // checked FILE* too, as the bytes of one encoded in memory are.
  bool out_takes_proxy = false;
  if (!e.in_memory) out_takes_proxy = create_output(path, path)->supports("ioproxy");
  write_file_atomically(path, [&](const std::string& tmp) {
    FILE* file = nullptr;
    if (e.in_memory || out_takes_proxy) {
      file = std::fopen(tmp.c_str(), "wb");
      if (!file) throw IoError(path + ": write failed (cannot create " + tmp + ": " + std::strerror(errno) + ")");
    }
    std::optional<CheckedFile> proxy;  // outlives `out`, whose destructor may still write
    if (file) proxy.emplace(file);
    std::string err;
    if (e.in_memory) {
      proxy->write(e.bytes.data(), e.bytes.size());
    } else {
      auto out = create_output(path, tmp);
      if (proxy) out->set_ioproxy(&*proxy);
      err = encode_into(*out, tmp, lower_extension(path), e.image, e.options);
    }
    if (file) {
      const int ce = close_checked(file, *proxy);
      if (err.empty() && ce != 0) err = std::strerror(ce);
    }
    if (!err.empty()) throw IoError(path + ": write failed (" + err + ")");
  });
}

void write_image(const std::string& path, const Image& image, const WriteOptions& options) {
  write_encoded(encode_image(path, image, options));
}

namespace {

// Where a pattern's frame number goes: the first printf-style %d / %0Nd, else
// the one run of '#' (zero-padded to its length; two runs are refused).
struct Placeholder {
  std::size_t pos = 0, length = 0;
  int width = 0;
  bool zero_pad = false;
};

// A width beyond kMaxFramePadding is refused: no file system takes a name
// that long (NAME_MAX is 255 bytes), and the digits would only be padding.
[[noreturn]] void too_wide(const std::string& pattern, const std::string& width) {
  throw InputError("frame pattern '" + echo(pattern, 100) + "': a frame number padded to " + echo(width) +
                   " digits is too wide (at most " + std::to_string(kMaxFramePadding) + ")");
}

std::optional<Placeholder> find_placeholder(const std::string& pattern) {
  // The first "%(0?)([0-9]*)d", scanned by hand: std::regex recurses once per
  // character and overflowed the stack on a run of tens of thousands of digits.
  std::optional<Placeholder> printf_match;
  std::string digits;
  for (std::size_t i = pattern.find('%'); i != std::string::npos && !printf_match; i = pattern.find('%', i + 1)) {
    std::size_t j = i + 1;
    const bool zero = j < pattern.size() && pattern[j] == '0';
    if (zero) ++j;
    std::size_t k = j;
    while (k < pattern.size() && pattern[k] >= '0' && pattern[k] <= '9') ++k;
    if (k < pattern.size() && pattern[k] == 'd') {
      printf_match = Placeholder{i, k - i + 1, 0, zero};
      digits = pattern.substr(j, k - j);
    }
  }
  if (printf_match) {
    // Leading zeros belong to the width ("%0004d" is 4): strip them before
    // the length check so that stoi never sees more than 4 digits.
    const std::size_t nz = std::min(digits.find_first_not_of('0'), digits.size());
    if (digits.size() - nz > 4) too_wide(pattern, digits.substr(nz));
    const int width = digits.size() > nz ? std::stoi(digits.substr(nz)) : 0;
    if (width > kMaxFramePadding) too_wide(pattern, std::to_string(width));
    printf_match->width = width;
    return printf_match;
  }
  const auto end = pattern.find_last_of('#');
  if (end == std::string::npos) return std::nullopt;
  auto begin = end;
  while (begin > 0 && pattern[begin - 1] == '#') --begin;
  if (end - begin + 1 > static_cast<std::size_t>(kMaxFramePadding))
    too_wide(pattern, std::to_string(end - begin + 1));
  // One number per name: a second run would stay literal, silently (only the
  // last run was once replaced, so "f.##.####.exr" named every frame f.##.*).
  if (const auto first = pattern.find('#'); first < begin) {
    int runs = 1;
    for (std::size_t i = first; i < begin; ++i) runs += pattern[i] == '#' && (i + 1 == begin || pattern[i + 1] != '#');
    throw InputError("frame pattern '" + echo(pattern, 100) + "' has " + std::to_string(runs) +
                     " runs of '#': the frame number goes in one (keep one run, or write it as %04d, "
                     "which leaves every '#' as it is)");
  }
  return Placeholder{begin, end - begin + 1, static_cast<int>(end - begin + 1), true};
}

Placeholder placeholder_or_throw(const std::string& pattern) {
  const auto p = find_placeholder(pattern);
  if (!p)
    throw InputError("output pattern '" + pattern + "' has no frame placeholder (use #### or %04d)");
  return *p;
}

}  // namespace

bool has_frame_placeholder(const std::string& pattern) { return find_placeholder(pattern).has_value(); }

std::string frame_path(const std::string& pattern, std::int64_t frame) {
  const Placeholder p = placeholder_or_throw(pattern);
  // As printf's %0*lld / %*lld, without a fixed buffer (one of 64 bytes once
  // cut every name of a wider pattern to the same text): the sign counts in
  // the width and zeros go after it.
  std::string number = std::to_string(frame);
  if (number.size() < static_cast<std::size_t>(p.width)) {
    const std::size_t fill = static_cast<std::size_t>(p.width) - number.size();
    if (p.zero_pad) number.insert(frame < 0 ? 1 : 0, fill, '0');
    else number.insert(0, fill, ' ');
  }
  return pattern.substr(0, p.pos) + number + pattern.substr(p.pos + p.length);
}

std::pair<std::string, std::string> frame_pattern_parts(const std::string& pattern) {
  const Placeholder p = placeholder_or_throw(pattern);
  return {pattern.substr(0, p.pos), pattern.substr(p.pos + p.length)};
}

}  // namespace accumcl
