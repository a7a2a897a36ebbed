// Textures and the checks every mesh source shares (mesh_files.hpp).
#include "accumcl/error.hpp"
#include "accumcl/image_io.hpp"
#include "mesh_files.hpp"

#include <cmath>
#include <cstring>
#include <string>

namespace accumcl {
namespace {

void check_size(const std::string& name, std::int64_t width, std::int64_t height) {
  if (width < 1 || height < 1) throw InputError(name + ": an empty texture");
  if (width * height > kMaxTextureTexels)
    throw InputError(name + ": " + std::to_string(width) + "x" + std::to_string(height) +
                     " texels is beyond the bound of " + std::to_string(kMaxTextureTexels) + " for a texture");
}

// RGBA from 1 (grey), 2 (grey, alpha), 3 (RGB) or 4 (RGBA) components.
std::array<float, 4> rgba(const float* c, int components) {
  switch (components) {
    case 1: return {c[0], c[0], c[0], 1.0f};
    case 2: return {c[0], c[0], c[0], c[1]};
    case 3: return {c[0], c[1], c[2], 1.0f};
    default: return {c[0], c[1], c[2], c[3]};
  }
}

}  // namespace

std::shared_ptr<Texture> read_texture(const std::string& path, const std::string& name, Wrap wrap_s,
                                      Wrap wrap_t) {
  // The size from the header first: a texture beyond the bound is refused
  // before its pixels are read.
  auto readable = [&](auto read) {
    try {
      return read();
    } catch (const InputError& e) {
      // read_image names the full path; the message names the texture as given.
      std::string why = e.what();
      if (why.rfind(path + ": ", 0) == 0) why = why.substr(path.size() + 2);
      throw InputError(name + ": texture: " + why);
    }
  };
  const ImageSpec spec = readable([&] { return read_image_spec(path); });
  check_size(name, spec.width, spec.height);
  const Image image = readable([&] { return read_image(path); });
  check_size(name, image.width, image.height);
  if (image.channels < 1 || image.channels > 4)
    throw InputError(name + ": texture: " + std::to_string(image.channels) +
                     " channels (expected 1 to 4: grey, grey and alpha, RGB, RGBA)");
  auto t = std::make_shared<Texture>();
  t->path = name;
  t->width = image.width;
  t->height = image.height;
  t->wrap_s = wrap_s;
  t->wrap_t = wrap_t;
  t->texels.resize(static_cast<std::size_t>(image.width) * image.height);
  for (std::size_t i = 0; i < t->texels.size(); ++i) {
    t->texels[i] = rgba(&image.pixels[i * image.channels], image.channels);
    for (float v : t->texels[i])
      if (!std::isfinite(v)) throw InputError(name + ": texture: a texel that is not a finite number");
  }
  return t;
}

std::shared_ptr<Texture> texture_from_texels(const std::string& name, int width, int height, int components,
                                             int bits, const unsigned char* data, Wrap wrap_s, Wrap wrap_t) {
  check_size(name, width, height);
  if (components < 1 || components > 4 || (bits != 8 && bits != 16))
    throw InputError(name + ": " + std::to_string(components) + " components of " + std::to_string(bits) +
                     " bits (expected 1 to 4 of 8 or 16 bits)");
  auto t = std::make_shared<Texture>();
  t->path = name;
  t->width = width;
  t->height = height;
  t->wrap_s = wrap_s;
  t->wrap_t = wrap_t;
  t->texels.resize(static_cast<std::size_t>(width) * height);
  for (std::size_t i = 0; i < t->texels.size(); ++i) {
    float c[4];
    for (int k = 0; k < components; ++k) {
      const std::size_t at = i * components + k;
      if (bits == 8) {
        c[k] = static_cast<float>(data[at]) / 255.0f;
      } else {
        // 16-bit samples in the machine's order (as stb_image gives them).
        std::uint16_t v;
        std::memcpy(&v, data + 2 * at, 2);
        c[k] = static_cast<float>(v) / 65535.0f;
      }
    }
    t->texels[i] = rgba(c, components);
  }
  return t;
}

std::string triangle_bound_text(std::int64_t max_triangles) {
  const std::string bound = std::to_string(kMaxWorldTriangles);
  if (max_triangles >= kMaxWorldTriangles) return "more than " + bound + " triangles (the bound of a scene)";
  return "more than the " + std::to_string(max_triangles) + " triangles left of the bound of a scene (" + bound +
         " in all, over its meshes)";
}

void check_mesh(const MeshData& mesh, const std::string& where) {
  const std::size_t n = mesh.positions.size();
  auto finite = [&](const auto& list, const char* what) {
    for (std::size_t i = 0; i < list.size(); ++i)
      for (float v : list[i])
        if (!std::isfinite(v))
          throw InputError(where + ": " + what + " " + std::to_string(i) + " is not finite (" +
                           (std::isnan(v) ? "NaN" : "Inf") + ")");
  };
  finite(mesh.positions, "position");
  finite(mesh.normals, "normal");
  finite(mesh.colors, "colour");
  finite(mesh.uvs, "texture coordinate");
  auto per_position = [&](std::size_t size, const char* what) {
    if (size != 0 && size != n)
      throw InputError(where + ": " + std::to_string(size) + " " + what + " for " + std::to_string(n) +
                       " positions (expected none or one each)");
  };
  per_position(mesh.normals.size(), "normals");
  per_position(mesh.colors.size(), "colours");
  per_position(mesh.uvs.size(), "texture coordinates");
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    for (std::uint32_t i : mesh.triangles[t])
      if (i >= n)
        throw InputError(where + ": triangle " + std::to_string(t) + ": index " + std::to_string(i) +
                         " out of range (" + std::to_string(n) + " positions)");
}

}  // namespace accumcl
