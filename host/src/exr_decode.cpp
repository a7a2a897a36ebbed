// EXR frames for resample (image_decode.hpp), the floats OpenImageIO's read
// gives: ZIP, ZIPS and uncompressed scanline files through OpenImageIO
// (22.2 ms of CPU per rendered 1024^2 float frame against Imf::InputFile's
// 30.6, docs/performance.md, "Resample"); tiled files and RLE, PIZ and
// PXR24 through OpenEXR's C++ API, the half or float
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


#include <bit>
#include <cstdint>
#include <cstring>
#include <exception>
#include <memory>
#include <string>
#include <vector>

namespace accumcl::detail {

namespace {

}  // namespace

void set_exr_threads(int threads) { Imf::setGlobalThreadCount(threads); }

std::optional<ImageSpec> decode_exr(const std::string& path, const Destination& dest) {
  try {
    Imf::InputFile file(path.c_str(), Imf::globalThreadCount());
    const Imf::Header& header = file.header();
    if (header.hasType() && header.type() != Imf::SCANLINEIMAGE && header.type() != Imf::TILEDIMAGE)
      return std::nullopt;  // deep data
    // The compressions on which both readers were checked to agree (all but
    // the lossy B44, B44A, DWAA and DWAB, which are left to OpenImageIO: its
    // reader, through OpenEXR's core library, decodes B44 otherwise than
    // Imf::InputFile does, float channels included, which B44 stores as they
    // are, and refuses DWAA's float channels; tests/test_image_decode.cpp).
    // ZIP, ZIPS and uncompressed scanline files (what accumcl's writers and
    // ffmpeg write) are left to OpenImageIO as well: Imf::InputFile took
    // 30.6 ms of CPU per rendered 1024^2 float frame where OpenImageIO took
    // 22.2 (docs/performance.md, "Resample").
    if (header.compression() == Imf::NO_COMPRESSION || header.compression() == Imf::ZIPS_COMPRESSION ||
        header.compression() == Imf::ZIP_COMPRESSION)
      if (!header.hasTileDescription()) return std::nullopt;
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
