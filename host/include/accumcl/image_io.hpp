// Image files, through OpenImageIO. The only module that includes it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace accumcl {

// Linear float pixels, interleaved, rows top to bottom.
struct Image {
  int width = 0;
  int height = 0;
  int channels = 0;
  std::vector<float> pixels;  // width * height * channels

  Image() = default;
  Image(int w, int h, int c, float fill = 0.0f)
      : width(w), height(h), channels(c), pixels(static_cast<std::size_t>(w) * h * c, fill) {}
  float& at(int x, int y, int c) {
    return pixels[(static_cast<std::size_t>(y) * width + x) * channels + c];
  }
  float at(int x, int y, int c) const {
    return pixels[(static_cast<std::size_t>(y) * width + x) * channels + c];
  }
};

enum class Transfer { Linear, Srgb };

// The defaults of the encoders, chosen by measurement (docs/performance.md,
// "Writing frames"): lossless both, the cheapest that keeps files small.
inline constexpr const char* kDefaultExrCompression = "piz";
inline constexpr int kDefaultPngLevel = 2;

struct WriteOptions {
  Transfer transfer = Transfer::Linear;  // applied before 8/16-bit quantisation only
  // zlib level of PNG files, 0 (stored, no compression) to 9 (smallest),
  // with OpenImageIO's adaptive row filters; lossless at every level.
  int png_level = kDefaultPngLevel;
  // OpenEXR compression of .exr files ("none", "rle", "zips", "zip", "piz",
  // any OpenImageIO accepts); empty keeps kDefaultExrCompression.
  std::string exr_compression;
  // .exr channels as half floats (11 significant bits) instead of float:
  // for frames of 8-bit values k/255 (a --color unorm8 render), each of which
  // reads back to the same k (quantize_unorm8); other values are rounded.
  bool exr_half = false;
};

// Throws InputError("--exr-compression: unknown compression ...") unless
// `name` is one of the lossless OpenEXR compressions the commands take:
// none, rle, zips, zip, piz.
void check_exr_compression(const std::string& name);

// What a file holds, without reading the pixels.
struct ImageSpec {
  int width = 0, height = 0, channels = 0;
  int bits = 0;       // bits per channel of the stored format
  bool is_float = false;
};

// Reads any format OpenImageIO knows, converting to linear float (8-bit k ->
// k/255, 16-bit k -> k/65535). Throws InputError naming the path.
Image read_image(const std::string& path);
ImageSpec read_image_spec(const std::string& path);
// Reads straight into memory that dest(spec, bytes) returns (at least `bytes`
// bytes, interleaved): 8-bit unsigned files as their stored values k (bits 8,
// is_float false: to be read as k/255, as read_image converts them), every
// other file as the floats read_image gives. Returns the spec it passed.
ImageSpec read_image_into(const std::string& path,
                          const std::function<void*(const ImageSpec&, std::size_t)>& dest);

// Writes by extension: .exr and .tif/.tiff as float32 (negative values and
// full precision kept), .png/.ppm/.pgm/.jpg as 8-bit. 8-bit outputs clamp to [0,1] and
// round to nearest (q = floor(v*255 + 0.5)). The file is written under a
// temporary name in the same directory and renamed, so no half-written file
// is left under `path`. Throws IoError on failure, InputError for an unknown
// extension.
void write_image(const std::string& path, const Image& image, const WriteOptions& options = {});

// write_image in two steps, for writers that encode on other threads
// (accumcl/frame_writer.hpp): encode_image checks the image and encodes it
// into memory, and may run on several threads at once; write_encoded writes
// the bytes under their path as write_image does (a temporary name, then
// renamed). A format OpenImageIO cannot encode into memory (TIFF, PNM) keeps
// the image, and write_encoded encodes it into the temporary file.
// write_image(p, i, o) is write_encoded(encode_image(p, i, o)).
struct EncodedImage {
  std::string path;
  std::vector<unsigned char> bytes;  // the file, when encoded in memory
  Image image;                       // else the image, to encode at write time
  WriteOptions options;
  bool in_memory = false;
};
EncodedImage encode_image(const std::string& path, const Image& image, const WriteOptions& options = {});
EncodedImage encode_image(const std::string& path, Image&& image, const WriteOptions& options = {});
void write_encoded(const EncodedImage& encoded);

// True when `path` holds an image that reads back whole, width x height with
// `channels` channels: what --skip-existing (render, resample) takes for a
// frame already done. A missing, truncated or other-sized file is false.
bool image_complete(const std::string& path, int width, int height, int channels);

// Throws InputError unless write_image knows `path`'s extension; commands call
// it before any work so that a bad --out fails at once.
void check_image_extension(const std::string& path);

// Creates directory `dir` (and its parents) where it is missing and checks
// that a file can be written in it, before any work: InputError "NAME: cannot
// create the directory (why)" or "NAME: the directory is not writable".
void make_writable_directory(const std::string& dir, const std::string& name);

// Quantises as 8-bit outputs do: clamp to [0,1], round to nearest.
std::uint8_t quantize_unorm8(float v);
float srgb_encode(float linear);

// Expands a frame PATTERN: one printf-style %d / %0Nd (the first; any '#'
// then stays literal), else one run of '#' (zero-padded to the run's length).
// A pattern with neither is an InputError, and so is one with two runs of '#'
// and no %d, or one padded wider than kMaxFramePadding digits (here and in
// has_frame_placeholder and frame_pattern_parts).
inline constexpr int kMaxFramePadding = 128;
std::string frame_path(const std::string& pattern, std::int64_t frame);
bool has_frame_placeholder(const std::string& pattern);
// The text before and after the placeholder frame_path replaces ("f." and ".exr"
// for "f.####.exr"); InputError without one.
std::pair<std::string, std::string> frame_pattern_parts(const std::string& pattern);

}  // namespace accumcl
