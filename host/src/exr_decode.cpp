// EXR frames for resample (image_decode.hpp), the floats OpenImageIO's read
// gives: ZIP, ZIPS and uncompressed scanline files decoded here (below:
// 5.9 ms of CPU per rendered 1024^2 float frame against OpenImageIO's 22.2
// and Imf::InputFile's 30.6, docs/performance.md, "Resample"); tiled files
// and RLE, PIZ and PXR24 through OpenEXR's C++ API, the half or float
// channels read by Imf::InputFile straight into the interleaved floats the
// mixer takes (half to float exactly), its thread pool sized by the caller.
// tests/test_image_decode.cpp compares both readers on float and half, RGB,
// RGBA and one-channel, scanline and tiled files of every compression.
#include "image_decode.hpp"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfPartType.h>
#include <ImfThreading.h>
#include <Imath/half.h>
#include <libdeflate.h>
#include <openexr.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <bit>
#include <cstdint>
#include <cstring>
#include <exception>
#include <memory>
#include <string>
#include <vector>

namespace accumcl::detail {

namespace {

// --- ZIP and uncompressed scanline files, decoded here --------------------------
//
// The layout every accumcl writer and ffmpeg write (scanline, ZIP, ZIPS or
// none, half or float channels): OpenEXR's core library reads the chunk
// table and each chunk's bytes (and checks them against the file), and the
// rest is done here: zlib decompression by libdeflate (about twice zlib's
// speed, Adler-32 checked), then the ZIP predictor and the byte interleave
// of OpenEXR's ZIP format (ImfZip.cpp: after inflating, t[i] += t[i-1] - 128,
// then the two halves interleaved, t[0], t[(n+1)/2], t[1], ...), here with
// SSE2 (16 bytes a step) where the scalar loops took a third of the time,
// and each scanline's planar channels (in the file's order, B G R) straight
// into the interleaved floats (R G B), half through Imath's exact conversion.

// t[i] = t[i-1] + t[i] - 128 (mod 256) for i >= 1: a running sum.
void undo_predictor(unsigned char* t, std::size_t n) {
  if (n < 2) return;
  std::size_t i = 1;
#if defined(__SSE2__)
  __m128i carry = _mm_set1_epi8(static_cast<char>(t[0]));
  const __m128i bias = _mm_set1_epi8(static_cast<char>(0x80));
  for (; i + 16 <= n; i += 16) {
    __m128i v = _mm_sub_epi8(_mm_loadu_si128(reinterpret_cast<const __m128i*>(t + i)), bias);
    v = _mm_add_epi8(v, _mm_slli_si128(v, 1));
    v = _mm_add_epi8(v, _mm_slli_si128(v, 2));
    v = _mm_add_epi8(v, _mm_slli_si128(v, 4));
    v = _mm_add_epi8(v, _mm_slli_si128(v, 8));
    v = _mm_add_epi8(v, carry);
    _mm_storeu_si128(reinterpret_cast<__m128i*>(t + i), v);
    // Byte 15 in every lane: the next block's carry.
    __m128i hi = _mm_unpackhi_epi8(v, v);
    hi = _mm_unpackhi_epi16(hi, hi);
    carry = _mm_shuffle_epi32(hi, 0xff);
  }
#endif
  for (; i < n; ++i) t[i] = static_cast<unsigned char>(t[i - 1] + t[i] - 128);
}

// out[2k] = t[k], out[2k+1] = t[(n+1)/2 + k].
void interleave(const unsigned char* t, unsigned char* out, std::size_t n) {
  const std::size_t half = (n + 1) / 2, pairs = n / 2;
  const unsigned char* a = t;
  const unsigned char* b = t + half;
  std::size_t k = 0;
#if defined(__SSE2__)
  for (; k + 16 <= pairs; k += 16) {
    const __m128i x = _mm_loadu_si128(reinterpret_cast<const __m128i*>(a + k));
    const __m128i y = _mm_loadu_si128(reinterpret_cast<const __m128i*>(b + k));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 2 * k), _mm_unpacklo_epi8(x, y));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 2 * k + 16), _mm_unpackhi_epi8(x, y));
  }
#endif
  for (; k < pairs; ++k) {
    out[2 * k] = a[k];
    out[2 * k + 1] = b[k];
  }
  if (n % 2) out[n - 1] = a[pairs];
}

struct ContextFinish {
  void operator()(exr_context_t c) const { exr_finish(&c); }
};
struct DecompressorFree {
  void operator()(libdeflate_decompressor* d) const { libdeflate_free_decompressor(d); }
};

// The file read here when it is of that layout; nullopt (before dest is
// called, unless the file is damaged) for any other.
std::optional<ImageSpec> decode_zip_scanlines(const std::string& path, const Destination& dest) {
  if constexpr (std::endian::native != std::endian::little) return std::nullopt;
  exr_context_initializer_t init = EXR_DEFAULT_CONTEXT_INITIALIZER;
  init.error_handler_fn = [](exr_const_context_t, exr_result_t, const char*) {};  // no line of its own
  exr_context_t raw_ctx = nullptr;
  if (exr_start_read(&raw_ctx, path.c_str(), &init) != EXR_ERR_SUCCESS) {
    if (raw_ctx) exr_finish(&raw_ctx);
    return std::nullopt;
  }
  const std::unique_ptr<std::remove_pointer_t<exr_context_t>, ContextFinish> ctx(raw_ctx);
  int parts = 0;
  exr_storage_t storage{};
  exr_compression_t comp{};
  const exr_attr_chlist_t* list = nullptr;
  exr_attr_box2i_t dw{};
  int32_t lines_per_chunk = 0, chunks = 0;
  if (exr_get_count(raw_ctx, &parts) != EXR_ERR_SUCCESS || parts != 1 ||
      exr_get_storage(raw_ctx, 0, &storage) != EXR_ERR_SUCCESS || storage != EXR_STORAGE_SCANLINE ||
      exr_get_compression(raw_ctx, 0, &comp) != EXR_ERR_SUCCESS ||
      (comp != EXR_COMPRESSION_NONE && comp != EXR_COMPRESSION_ZIPS && comp != EXR_COMPRESSION_ZIP) ||
      exr_get_channels(raw_ctx, 0, &list) != EXR_ERR_SUCCESS || !list ||
      exr_get_data_window(raw_ctx, 0, &dw) != EXR_ERR_SUCCESS ||
      exr_get_scanlines_per_chunk(raw_ctx, 0, &lines_per_chunk) != EXR_ERR_SUCCESS || lines_per_chunk < 1 ||
      exr_get_chunk_count(raw_ctx, 0, &chunks) != EXR_ERR_SUCCESS)
    return std::nullopt;
  // The channels, in the file's (sorted) order, and where each goes.
  const int nc = list->num_channels;
  if (nc < 1 || nc > 4) return std::nullopt;
  std::vector<std::string> names;
  std::vector<bool> is_half;
  for (int k = 0; k < nc; ++k) {
    const exr_attr_chlist_entry_t& e = list->entries[k];
    if (e.x_sampling != 1 || e.y_sampling != 1) return std::nullopt;
    if (e.pixel_type != EXR_PIXEL_HALF && e.pixel_type != EXR_PIXEL_FLOAT) return std::nullopt;
    names.emplace_back(e.name.str ? std::string(e.name.str, static_cast<std::size_t>(e.name.length)) : "");
    is_half.push_back(e.pixel_type == EXR_PIXEL_HALF);
  }
  std::vector<int> slot;  // file channel k -> interleaved position
  if (names == std::vector<std::string>{"B", "G", "R"}) slot = {2, 1, 0};
  else if (names == std::vector<std::string>{"A", "B", "G", "R"}) slot = {3, 2, 1, 0};
  else if (nc == 1) slot = {0};
  else return std::nullopt;
  const long long w = static_cast<long long>(dw.max.x) - dw.min.x + 1;
  const long long h = static_cast<long long>(dw.max.y) - dw.min.y + 1;
  if (w <= 0 || h <= 0 || w > (1LL << 30) / h) return std::nullopt;
  if (static_cast<long long>(chunks) != (h + lines_per_chunk - 1) / lines_per_chunk) return std::nullopt;
  std::size_t line_bytes = 0;
  for (int k = 0; k < nc; ++k) line_bytes += static_cast<std::size_t>(w) * (is_half[k] ? 2 : 4);

  ImageSpec out;
  out.width = static_cast<int>(w);
  out.height = static_cast<int>(h);
  out.channels = nc;
  out.bits = 32;
  out.is_float = true;
  const std::size_t c = static_cast<std::size_t>(nc), width = static_cast<std::size_t>(w);
  auto* px = static_cast<float*>(dest(out, width * static_cast<std::size_t>(h) * c * sizeof(float)));

  thread_local std::unique_ptr<libdeflate_decompressor, DecompressorFree> inflater(libdeflate_alloc_decompressor());
  thread_local std::vector<unsigned char> packed, unpacked, ordered;
  if (!inflater) return std::nullopt;
  for (int32_t chunk = 0; chunk < chunks; ++chunk) {
    exr_chunk_info_t ci{};
    const int y = dw.min.y + chunk * lines_per_chunk;
    if (exr_read_scanline_chunk_info(raw_ctx, 0, y, &ci) != EXR_ERR_SUCCESS || ci.start_y != y || ci.height < 1 ||
        ci.height > lines_per_chunk || static_cast<long long>(ci.start_y) + ci.height - 1 > dw.max.y)
      throw std::runtime_error("bad chunk");
    const std::size_t size = line_bytes * static_cast<std::size_t>(ci.height);
    if (ci.unpacked_size != size) throw std::runtime_error("bad chunk size");
    packed.resize(static_cast<std::size_t>(ci.packed_size));
    if (exr_read_chunk(raw_ctx, 0, &ci, packed.data()) != EXR_ERR_SUCCESS) throw std::runtime_error("bad chunk");
    const unsigned char* data = packed.data();
    // A chunk that compression did not make smaller is stored as it is.
    if (comp != EXR_COMPRESSION_NONE && ci.packed_size < size) {
      unpacked.resize(size);
      ordered.resize(size);
      std::size_t got = 0;
      if (libdeflate_zlib_decompress(inflater.get(), packed.data(), packed.size(), unpacked.data(), size, &got) !=
              LIBDEFLATE_SUCCESS ||
          got != size)
        throw std::runtime_error("bad zip data");
      undo_predictor(unpacked.data(), size);
      interleave(unpacked.data(), ordered.data(), size);
      data = ordered.data();
    } else if (ci.packed_size != size) {
      throw std::runtime_error("bad chunk size");
    }
    // Each line: channel after channel, w little-endian values each.
    for (int l = 0; l < ci.height; ++l) {
      float* row = px + static_cast<std::size_t>(ci.start_y - dw.min.y + l) * width * c;
      for (std::size_t k = 0; k < c; ++k) {
        float* o = row + slot[k];
        if (is_half[k]) {
          for (std::size_t x = 0; x < width; ++x, data += 2) {
            std::uint16_t bits;
            std::memcpy(&bits, data, 2);
            Imath::half v;
            v.setBits(bits);
            o[x * c] = static_cast<float>(v);
          }
        } else if (c == 1) {
          std::memcpy(o, data, width * 4);
          data += width * 4;
        } else {
          for (std::size_t x = 0; x < width; ++x, data += 4) std::memcpy(o + x * c, data, 4);
        }
      }
    }
  }
  return out;
}

}  // namespace

void set_exr_threads(int threads) { Imf::setGlobalThreadCount(threads); }

std::optional<ImageSpec> decode_exr(const std::string& path, const Destination& dest) {
  try {
    if (std::optional<ImageSpec> s = decode_zip_scanlines(path, dest)) return s;
    Imf::InputFile file(path.c_str(), Imf::globalThreadCount());
    const Imf::Header& header = file.header();
    if (header.hasType() && header.type() != Imf::SCANLINEIMAGE && header.type() != Imf::TILEDIMAGE)
      return std::nullopt;  // deep data
    // The compressions on which both readers were checked to agree (all but
    // the lossy B44, B44A, DWAA and DWAB, which are left to OpenImageIO: its
    // reader, through OpenEXR's core library, decodes B44 otherwise than
    // Imf::InputFile does, float channels included, which B44 stores as they
    // are, and refuses DWAA's float channels; tests/test_image_decode.cpp).
    switch (header.compression()) {
      case Imf::NO_COMPRESSION:
      case Imf::RLE_COMPRESSION:
      case Imf::ZIPS_COMPRESSION:
      case Imf::ZIP_COMPRESSION:
      case Imf::PIZ_COMPRESSION:
      case Imf::PXR24_COMPRESSION: break;
      default: return std::nullopt;
    }
    // OpenImageIO's channel order: R, G, B, A; a single channel as it is.
    const Imf::ChannelList& list = header.channels();
    std::vector<std::string> names;
    for (auto it = list.begin(); it != list.end(); ++it) {
      const Imf::Channel& ch = it.channel();
      if (ch.xSampling != 1 || ch.ySampling != 1) return std::nullopt;
      if (ch.type != Imf::HALF && ch.type != Imf::FLOAT) return std::nullopt;
      names.emplace_back(it.name());
    }
    // The list is sorted by name: A, B, G, R.
    if (names == std::vector<std::string>{"B", "G", "R"}) names = {"R", "G", "B"};
    else if (names == std::vector<std::string>{"A", "B", "G", "R"}) names = {"R", "G", "B", "A"};
    else if (names.size() != 1) return std::nullopt;
    if (!file.isComplete()) return std::nullopt;  // OpenImageIO says what is missing

    const Imath::Box2i dw = header.dataWindow();
    const long long w = static_cast<long long>(dw.max.x) - dw.min.x + 1;
    const long long h = static_cast<long long>(dw.max.y) - dw.min.y + 1;
    if (w <= 0 || h <= 0 || w > (1LL << 30) / h) return std::nullopt;
    ImageSpec out;
    out.width = static_cast<int>(w);
    out.height = static_cast<int>(h);
    out.channels = static_cast<int>(names.size());
    out.bits = 32;
    out.is_float = true;
    const std::size_t c = names.size();
    const std::size_t n = static_cast<std::size_t>(w) * static_cast<std::size_t>(h) * c;
    auto* px = static_cast<float*>(dest(out, n * sizeof(float)));
    Imf::FrameBuffer fb;
    for (std::size_t k = 0; k < c; ++k)
      fb.insert(names[k], Imf::Slice::Make(Imf::FLOAT, px + k, dw, c * sizeof(float),
                                           c * sizeof(float) * static_cast<std::size_t>(w)));
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    return out;
  } catch (const std::exception&) {
    return std::nullopt;  // OpenImageIO reads it again and says what is wrong
  }
}

}  // namespace accumcl::detail
