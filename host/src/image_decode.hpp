// The fast decoders behind read_image_into (image_io.cpp): PNG through
// libdeflate or libspng (png_decode.cpp), EXR through OpenEXR's core library
// and libdeflate or its C++ API (exr_decode.cpp).
// Each gives the pixels OpenImageIO's read gives, bit for bit
// (tests/test_image_decode.cpp), and leaves to OpenImageIO what it does not take.
#pragma once

#include "accumcl/image_io.hpp"

#include <cstddef>
#include <functional>
#include <optional>
#include <string>

namespace accumcl::detail {

using Destination = std::function<void*(const ImageSpec&, std::size_t)>;

// The 8-byte PNG signature at the start of `data` (`size` bytes).
bool is_png_signature(const unsigned char* data, std::size_t size);

// What OpenImageIO reports for the PNG file `path` (its header chunks read
// through libspng): 1 to 4 channels (palette as RGB, a tRNS chunk as one more
// channel, alpha), bits 8 for bit depths up to 8, 16 for 16. nullopt where
// libspng refuses the header (OpenImageIO then says what is wrong).
std::optional<ImageSpec> png_spec(const std::string& path);

// Decodes the whole PNG file `data` (`size` bytes, already checked by
// image_io.cpp's chunk and CRC check) into dest's memory as read_image_into
// does: bytes k for bit depths up to 8 (1, 2 and 4 scaled to 0..255 as
// OpenImageIO's libpng does), floats k * (1/65535.f) for 16. nullopt where
// libspng finds something wrong (dest may have been called): OpenImageIO then
// reads the file and says what is wrong, as before.
std::optional<ImageSpec> decode_png(const std::string& path, const unsigned char* data, std::size_t size, const Destination& dest);

// Decodes the EXR file `path` into dest's memory as floats, when its layout
// is one this reader takes (one part, scanline or tiled, no subsampling,
// channels R,G,B[,A] or a single one, each half or float, compression none,
// RLE, ZIPS, ZIP, PIZ or PXR24: OpenImageIO's order);
// nullopt, before dest is called, for any other (OpenImageIO reads those).
// Throws InputError "PATH: cannot read pixels (...)" for a damaged file.
std::optional<ImageSpec> decode_exr(const std::string& path, const Destination& dest);

// The threads OpenEXR's pool has for decode_exr (0: decode in the caller's
// thread only). A process-wide setting.
void set_exr_threads(int threads);

}  // namespace accumcl::detail
