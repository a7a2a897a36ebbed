// PNG frames for resample (image_decode.hpp): the pixels OpenImageIO's
// libpng-based reader gives, in its layout, decoded by libspng: 8.8 ms of
// CPU per rendered 1024^2 RGB frame against OpenImageIO's 10.0
// (docs/performance.md, "Resample").
//
// OpenImageIO 2.4's PNG reader (with oiio:UnassociatedAlpha, as the readers
// here ask) expands a palette to RGB, a grey sample of 1, 2 or 4 bits to 8
// (scaled: 1 bit 0/255, 2 bits k * 85, 4 bits k * 17), a tRNS chunk to one
// more channel, alpha (0 where a sample equals the tRNS colour, else the
// maximum; the palette's tRNS entries, 255 past them), and keeps 16-bit
// samples, which read_image_into converts to float as k * (1/65535.f). It
// applies no gamma (a gAMA chunk is only reported as oiio:Gamma) and ignores
// sBIT. The same is done here; tests/test_image_decode.cpp compares both
// readers on a corpus of PNG files it writes itself.
#include "image_decode.hpp"

#include "accumcl/error.hpp"

#include <spng.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <vector>

namespace accumcl::detail {

namespace {

struct CtxFree {
  void operator()(spng_ctx* c) const { spng_ctx_free(c); }
};
using Ctx = std::unique_ptr<spng_ctx, CtxFree>;

struct FileClose {
  void operator()(FILE* f) const { std::fclose(f); }
};

// A decoder context: CRC errors refused in critical chunks (image_io.cpp
// found those already, with its own message), ancillary chunks with a bad
// CRC dropped, as libpng does. `checked`: the file's chunk CRCs were checked
// (every IDAT byte is as written), so the zlib stream's Adler-32 of the
// decompressed bytes, a tenth of the decoding time, is not computed again.
Ctx new_context(bool checked) {
  Ctx ctx(spng_ctx_new(checked ? SPNG_CTX_IGNORE_ADLER32 : 0));
  if (ctx) spng_set_crc_action(ctx.get(), SPNG_CRC_ERROR, SPNG_CRC_DISCARD);
  return ctx;
}

// The layout OpenImageIO gives for a header.
struct Layout {
  spng_ihdr ihdr{};
  bool has_trns = false;
  spng_trns trns{};
  int channels = 0;
  bool sixteen = false;
};

// The header chunks of `ctx`: false where libspng refuses them, or where
// the layout is not a valid PNG one (left to OpenImageIO).
bool layout_of(spng_ctx* ctx, Layout& l) {
  if (spng_get_ihdr(ctx, &l.ihdr) != 0) return false;
  const int rc = spng_get_trns(ctx, &l.trns);
  if (rc != 0 && rc != SPNG_ECHUNKAVAIL) return false;
  l.has_trns = rc == 0;
  int base = 0;
  switch (l.ihdr.color_type) {
    case SPNG_COLOR_TYPE_GRAYSCALE: base = 1; break;
    case SPNG_COLOR_TYPE_GRAYSCALE_ALPHA: base = 2; break;
    case SPNG_COLOR_TYPE_TRUECOLOR: base = 3; break;
    case SPNG_COLOR_TYPE_TRUECOLOR_ALPHA: base = 4; break;
    case SPNG_COLOR_TYPE_INDEXED: base = 3; break;
    default: return false;
  }
  const bool alpha_type = l.ihdr.color_type == SPNG_COLOR_TYPE_GRAYSCALE_ALPHA ||
                          l.ihdr.color_type == SPNG_COLOR_TYPE_TRUECOLOR_ALPHA;
  if (alpha_type && l.has_trns) return false;  // not allowed by the format: left to libpng's judgement
  l.channels = base + (l.has_trns ? 1 : 0);
  l.sixteen = l.ihdr.bit_depth == 16;
  return l.ihdr.width > 0 && l.ihdr.height > 0;
}

ImageSpec spec_of(const Layout& l) {
  ImageSpec s;
  s.width = static_cast<int>(l.ihdr.width);
  s.height = static_cast<int>(l.ihdr.height);
  s.channels = l.channels;
  s.bits = l.sixteen ? 16 : 8;
  s.is_float = false;
  return s;
}

// libspng's whole-image decode into `out` (exactly `len` bytes in format `fmt`).
bool decode_as(spng_ctx* ctx, void* out, std::size_t len, int fmt, int flags) {
  std::size_t need = 0;
  if (spng_decoded_image_size(ctx, fmt, &need) != 0 || need != len) return false;
  return spng_decode_image(ctx, out, len, fmt, flags) == 0;
}

thread_local std::vector<unsigned char> scratch;

unsigned char* scratch_bytes(std::size_t n) {
  if (scratch.size() < n) scratch.resize(n);
  return scratch.data();
}

}  // namespace

bool is_png_signature(const unsigned char* data, std::size_t size) {
  static constexpr unsigned char kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  return size >= 8 && std::memcmp(data, kSignature, 8) == 0;
}

std::optional<ImageSpec> png_spec(const std::string& path) {
  std::unique_ptr<FILE, FileClose> f(std::fopen(path.c_str(), "rb"));
  if (!f) return std::nullopt;
  Ctx ctx = new_context(false);
  if (!ctx || spng_set_png_file(ctx.get(), f.get()) != 0) return std::nullopt;
  Layout l;
  if (!layout_of(ctx.get(), l)) return std::nullopt;
  return spec_of(l);
}

std::optional<ImageSpec> decode_png(const std::string&, const unsigned char* data, std::size_t size,
                                    const Destination& dest) {
  Ctx ctx = new_context(true);
  if (!ctx || spng_set_png_buffer(ctx.get(), data, size) != 0) return std::nullopt;
  Layout l;
  if (!layout_of(ctx.get(), l)) return std::nullopt;
  const ImageSpec header = spec_of(l);
  const std::size_t w = l.ihdr.width, h = l.ihdr.height, c = static_cast<std::size_t>(l.channels);
  const std::size_t pixels = w * h, n = pixels * c;
  ImageSpec out = header;
  out.bits = l.sixteen ? 32 : 8;
  out.is_float = l.sixteen;
  spng_ctx* s = ctx.get();
  const int type = l.ihdr.color_type;

  if (!l.sixteen) {
    auto* dst = static_cast<unsigned char*>(dest(out, n));
    if (type == SPNG_COLOR_TYPE_INDEXED) {
      if (!decode_as(s, dst, n, l.has_trns ? SPNG_FMT_RGBA8 : SPNG_FMT_RGB8, l.has_trns ? SPNG_DECODE_TRNS : 0))
        return std::nullopt;
      return out;
    }
    if (type == SPNG_COLOR_TYPE_GRAYSCALE && l.ihdr.bit_depth < 8) {
      // libspng's G8 scales a sample of d bits to 8 as libpng does (k * 255 / (2^d - 1)).
      if (!l.has_trns) {
        if (!decode_as(s, dst, n, SPNG_FMT_G8, 0)) return std::nullopt;
        return out;
      }
      unsigned char* g = scratch_bytes(pixels);
      if (!decode_as(s, g, pixels, SPNG_FMT_G8, 0)) return std::nullopt;
      const unsigned top = (1u << l.ihdr.bit_depth) - 1u;
      // The key is a sample of d bits (a larger value matches no sample).
      const unsigned key = l.trns.gray <= top ? l.trns.gray * (255u / top) : 256u;
      for (std::size_t i = 0; i < pixels; ++i) {
        dst[2 * i] = g[i];
        dst[2 * i + 1] = g[i] == key ? 0 : 255;
      }
      return out;
    }
    if (!l.has_trns) {
      if (!decode_as(s, dst, n, SPNG_FMT_PNG, 0)) return std::nullopt;
      return out;
    }
    // 8-bit grey or RGB with a tRNS colour key: alpha 0 on the key, 255 elsewhere.
    const std::size_t base = c - 1;
    unsigned char* raw = scratch_bytes(pixels * base);
    if (!decode_as(s, raw, pixels * base, SPNG_FMT_PNG, 0)) return std::nullopt;
    const unsigned key[3] = {base == 1 ? l.trns.gray : l.trns.red, l.trns.green, l.trns.blue};
    for (std::size_t i = 0; i < pixels; ++i) {
      bool match = true;
      for (std::size_t k = 0; k < base; ++k) {
        dst[i * c + k] = raw[i * base + k];
        match = match && raw[i * base + k] == key[k];
      }
      dst[i * c + base] = match ? 0 : 255;
    }
    return out;
  }

  // 16 bits: the samples (host order), then floats k * (1/65535.f), as
  // OpenImageIO converts its UINT16 read to FLOAT.
  const std::size_t base = l.has_trns ? c - 1 : c;
  auto* raw = reinterpret_cast<std::uint16_t*>(scratch_bytes(pixels * base * 2));
  if (!decode_as(s, raw, pixels * base * 2, SPNG_FMT_PNG, 0)) return std::nullopt;
  auto* dst = static_cast<float*>(dest(out, n * sizeof(float)));
  constexpr float kScale = 1.0f / 65535.0f;
  if (!l.has_trns) {
    for (std::size_t i = 0; i < n; ++i) dst[i] = static_cast<float>(raw[i]) * kScale;
    return out;
  }
  const unsigned key[3] = {base == 1 ? l.trns.gray : l.trns.red, l.trns.green, l.trns.blue};
  for (std::size_t i = 0; i < pixels; ++i) {
    bool match = true;
    for (std::size_t k = 0; k < base; ++k) {
      dst[i * c + k] = static_cast<float>(raw[i * base + k]) * kScale;
      match = match && raw[i * base + k] == key[k];
    }
    dst[i * c + base] = match ? 0.0f : 65535.0f * kScale;
  }
  return out;
}

}  // namespace accumcl::detail
