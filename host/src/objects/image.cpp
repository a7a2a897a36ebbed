#include "accumcl/objects/image.hpp"

#include "object_math.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace accumcl {
using namespace objects;

namespace {

// A texel that is Inf paints Inf pixels (exit 0), one that is NaN fails only
// when a frame is written, naming no sprite: refused here, naming the file,
// the first such texel and how many there are. EXR and float TIFF hold them.
void check_finite(const Image& image, const std::string& path, const ObjectFields& f) {
  std::size_t bad = 0, first = 0;
  for (std::size_t i = 0; i < image.pixels.size(); ++i)
    if (!std::isfinite(image.pixels[i]) && bad++ == 0) first = i;
  if (bad == 0) return;
  const std::size_t ch = static_cast<std::size_t>(image.channels), texel = first / ch;
  const std::size_t x = texel % static_cast<std::size_t>(image.width), y = texel / static_cast<std::size_t>(image.width);
  const float v = image.pixels[first];
  f.fail("path", path + ": texel (" + std::to_string(x) + ", " + std::to_string(y) + ") channel " +
                     std::to_string(first % ch) + " is " + (std::isnan(v) ? "NaN" : v > 0 ? "+Inf" : "-Inf") +
                     " (" + std::to_string(bad) + " of " + std::to_string(image.pixels.size()) +
                     " values are not finite): a sprite's texels must be finite numbers");
}

}  // namespace

ImageObject ImageObject::parse(const ObjectFields& f, Vec2& position) {
  ImageObject o;
  o.path = f.string("path");
  o.image = f.image("path");
  if (o.image.channels > 4) f.fail("path", "expected an image of 1 to 4 channels");
  if (std::int64_t(o.image.width) * o.image.height > kMaxScenePixels) f.fail("path", "image too large");
  check_finite(o.image, o.path, f);
  // `position` is the top-left corner in the file; keep the centre.
  Vec2 corner;
  if (f.has("position")) corner = f.vec2("position");
  position = {corner.x + 0.5 * o.image.width, corner.y + 0.5 * o.image.height};
  return o;
}

bool ImageObject::coloured(const std::array<float, 3>&) const { return image.channels >= 3; }

void ImageObject::append_data(RecordData& data) const {
  data.texels.insert(data.texels.end(), image.pixels.begin(), image.pixels.end());
}

void ImageObject::pack(const ObjectPose& pose, RecordOffsets& offsets, ObjectRecord& r) const {
  ImageRecord& m = r.u.image;
  m.cx = static_cast<float>(pose.position.x);
  m.cy = static_cast<float>(pose.position.y);
  m.cos_a = static_cast<float>(std::cos(kTwoPi * pose.angle));
  m.sin_a = static_cast<float>(std::sin(kTwoPi * pose.angle));
  m.width = static_cast<float>(image.width);
  m.height = static_cast<float>(image.height);
  m.first_texel = offsets.texel;
  m.channels = static_cast<float>(image.channels);
  offsets.texel += static_cast<std::int32_t>(image.pixels.size());
}

Coverage ImageObject::cover(double dx, double dy, double angle) const {
  const double ca = std::cos(kTwoPi * angle), sa = std::sin(kTwoPi * angle);
  const double lx = dx * ca + dy * sa + 0.5 * image.width;
  const double ly = dy * ca - dx * sa + 0.5 * image.height;
  if (lx < 0 || ly < 0 || lx >= image.width || ly >= image.height) return {};
  const int tx = std::min(int(lx), image.width - 1);
  const int ty = std::min(int(ly), image.height - 1);
  const int ch = image.channels;
  Coverage c{true, false};
  if (ch <= 2) {
    c.rgb.fill(image.at(tx, ty, 0));
    if (ch == 2) c.alpha = image.at(tx, ty, 1);
  } else {
    for (int k = 0; k < 3; ++k) c.rgb[k] = image.at(tx, ty, k);
    if (ch == 4) c.alpha = image.at(tx, ty, 3);
  }
  return c;
}

void ImageObject::pack_exact(ExactObject& r, ExactScene& scene) const {
  r.param[0] = image.width;
  r.param[1] = image.height;
  r.first = static_cast<int>(scene.texels.size());
  r.count = image.channels;
  scene.texels.insert(scene.texels.end(), image.pixels.begin(), image.pixels.end());
}

Box ImageObject::bounds() const {
  return {-0.5 * image.width, -0.5 * image.height, 0.5 * image.width, 0.5 * image.height};
}

}  // namespace accumcl
