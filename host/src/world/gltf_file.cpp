// glTF 2.0 meshes (.gltf, .glb) through tinygltf (mesh_files.hpp). Debian's
// libtinygltf.so holds tinygltf's implementation (and decodes images with its
// stb_image), so no TINYGLTF_IMPLEMENTATION here. tinygltf checks the JSON;
// every range (an accessor within its buffer view, an index within its
// vertices, a node's children) is checked here, each naming the element.
#include "accumcl/error.hpp"
#include "mesh_files.hpp"

#include <tiny_gltf.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>

namespace accumcl {
namespace {

std::string first_line(const std::string& text) {
  std::string s = text.substr(0, text.find('\n'));
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ')) s.pop_back();
  return s;
}

// The model and the file's name, for messages: "model.gltf: accessors[3]: ...".
class Reader {
 public:
  Reader(const tinygltf::Model& model, const std::string& name) : model_(model), name_(name) {}

  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw InputError(name_ + ": " + where + ": " + what);
  }
  template <class T>
  const T& item(const std::vector<T>& list, int i, const char* kind, const std::string& from) const {
    if (i < 0 || std::size_t(i) >= list.size())
      fail(from, std::string(kind) + " " + std::to_string(i) + " out of range (" + std::to_string(list.size()) + ")");
    return list[std::size_t(i)];
  }

  // An accessor's elements as doubles (normalised integers as glTF maps
  // them), `width` each; `allowed` component types (0: any).
  struct Values {
    std::size_t count = 0;
    int width = 0;
    std::vector<double> v;  // count * width
  };
  Values read(int index, const std::string& from, std::initializer_list<int> types) const {
    const std::string where = "accessors[" + std::to_string(index) + "]";
    const tinygltf::Accessor& a = item(model_.accessors, index, "accessor", from);
    bool type_ok = false;
    for (int t : types) type_ok = type_ok || a.type == t;
    if (!type_ok) fail(where, "an accessor of the wrong type for " + from + " (" + type_name(a.type) + ")");
    if (a.sparse.isSparse) fail(where, "sparse accessors are not supported");
    const int width = tinygltf::GetNumComponentsInType(std::uint32_t(a.type));
    const int size = tinygltf::GetComponentSizeInBytes(std::uint32_t(a.componentType));
    if (width <= 0 || size <= 0 || a.componentType == TINYGLTF_COMPONENT_TYPE_DOUBLE)
      fail(where, "unknown componentType " + std::to_string(a.componentType));
    if (a.count == 0) fail(where, "count 0 (at least 1)");
    Values out;
    out.count = a.count;
    out.width = width;
    if (a.bufferView < 0) {  // no buffer view: zeros (glTF 3.6.2.1)
      if (a.count > std::size_t(kMaxWorldTriangles) * 3) fail(where, "count " + std::to_string(a.count) + " is beyond the bound of a scene");
      out.v.assign(a.count * std::size_t(width), 0.0);
      return out;
    }
    const tinygltf::BufferView& view = item(model_.bufferViews, a.bufferView, "bufferView", where);
    const std::string view_where = "bufferViews[" + std::to_string(a.bufferView) + "]";
    const tinygltf::Buffer& buffer = item(model_.buffers, view.buffer, "buffer", view_where);
    if (view.byteOffset > buffer.data.size() || view.byteLength > buffer.data.size() - view.byteOffset)
      fail(view_where, "bytes " + std::to_string(view.byteOffset) + " + " + std::to_string(view.byteLength) +
                           " beyond its buffer's " + std::to_string(buffer.data.size()));
    const std::size_t element = std::size_t(width) * std::size_t(size);
    const std::size_t stride = view.byteStride ? view.byteStride : element;
    if (stride < element) fail(view_where, "byteStride " + std::to_string(stride) + " below the element's " + std::to_string(element) + " bytes");
    if (a.byteOffset > view.byteLength || a.count > (view.byteLength - a.byteOffset) / stride + 1 ||
        a.byteOffset + (a.count - 1) * stride + element > view.byteLength)
      fail(where, std::to_string(a.count) + " elements from byte " + std::to_string(a.byteOffset) +
                      " run past its bufferView's " + std::to_string(view.byteLength) + " bytes");
    const unsigned char* base = buffer.data.data() + view.byteOffset + a.byteOffset;
    out.v.resize(a.count * std::size_t(width));
    for (std::size_t i = 0; i < a.count; ++i)
      for (int k = 0; k < width; ++k) {
        const unsigned char* p = base + i * stride + std::size_t(k) * std::size_t(size);
        out.v[i * std::size_t(width) + std::size_t(k)] = component(p, a.componentType, a.normalized);
      }
    for (std::size_t i = 0; i < out.v.size(); ++i)
      if (!std::isfinite(out.v[i]) || std::abs(out.v[i]) > 3.4028234663852886e38)
        fail(where, "element " + std::to_string(i / std::size_t(width)) + " is not finite (" +
                        (std::isnan(out.v[i]) ? "NaN" : "Inf") + ")");
    return out;
  }

  const tinygltf::Model& model() const { return model_; }
  const std::string& name() const { return name_; }

 private:
  static std::string type_name(int type) {
    switch (type) {
      case TINYGLTF_TYPE_SCALAR: return "SCALAR";
      case TINYGLTF_TYPE_VEC2: return "VEC2";
      case TINYGLTF_TYPE_VEC3: return "VEC3";
      case TINYGLTF_TYPE_VEC4: return "VEC4";
      default: return "type " + std::to_string(type);
    }
  }
  template <class T>
  static T load(const unsigned char* p) {
    T v;
    std::memcpy(&v, p, sizeof v);
    return v;
  }
  // glTF 2.0, 3.11 (normalised integers).
  static double component(const unsigned char* p, int type, bool normalized) {
    switch (type) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT: return load<float>(p);
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? load<std::uint8_t>(p) / 255.0 : load<std::uint8_t>(p);
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return normalized ? load<std::uint16_t>(p) / 65535.0 : load<std::uint16_t>(p);
      case TINYGLTF_COMPONENT_TYPE_BYTE: return normalized ? std::max(load<std::int8_t>(p) / 127.0, -1.0) : load<std::int8_t>(p);
      case TINYGLTF_COMPONENT_TYPE_SHORT: return normalized ? std::max(load<std::int16_t>(p) / 32767.0, -1.0) : load<std::int16_t>(p);
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: return load<std::uint32_t>(p);
      case TINYGLTF_COMPONENT_TYPE_INT: return load<std::int32_t>(p);
      default: return 0;
    }
  }

  const tinygltf::Model& model_;
  const std::string& name_;
};

// ---- nodes -----------------------------------------------------------------

std::vector<GltfNode> read_nodes(const Reader& r) {
  const auto& model = r.model();
  std::vector<GltfNode> nodes(model.nodes.size());
  for (std::size_t i = 0; i < model.nodes.size(); ++i) {
    const tinygltf::Node& n = model.nodes[i];
    const std::string where = "nodes[" + std::to_string(i) + "]";
    auto finite = [&](const std::vector<double>& v, std::size_t size, const char* key) {
      if (v.empty()) return false;
      if (v.size() != size) r.fail(where + "." + key, "expected " + std::to_string(size) + " numbers");
      for (double x : v)
        if (!std::isfinite(x)) r.fail(where + "." + key, "not finite (NaN or Inf)");
      return true;
    };
    GltfNode& g = nodes[i];
    if (finite(n.matrix, 16, "matrix")) {
      Mat4 m;
      for (int k = 0; k < 16; ++k) m.m[std::size_t(k)] = n.matrix[std::size_t(k)];  // both column-major
      g.matrix = m;
    }
    if (finite(n.translation, 3, "translation")) g.translation = {n.translation[0], n.translation[1], n.translation[2]};
    if (finite(n.scale, 3, "scale")) g.scale = {n.scale[0], n.scale[1], n.scale[2]};
    if (finite(n.rotation, 4, "rotation")) {
      const double len = std::sqrt(n.rotation[0] * n.rotation[0] + n.rotation[1] * n.rotation[1] +
                                   n.rotation[2] * n.rotation[2] + n.rotation[3] * n.rotation[3]);
      if (!(len > 0)) r.fail(where + ".rotation", "a zero quaternion is no rotation");
      g.rotation = {n.rotation[0] / len, n.rotation[1] / len, n.rotation[2] / len, n.rotation[3] / len};
    }
    for (int c : n.children) {
      r.item(model.nodes, c, "child node", where + ".children");
      GltfNode& child = nodes[std::size_t(c)];
      if (child.parent >= 0)
        r.fail("nodes[" + std::to_string(c) + "]", "a child of nodes[" + std::to_string(child.parent) + "] and of " +
                                                        where + " (a node has one parent)");
      child.parent = int(i);
    }
  }
  // A cycle: a walk up from some node that never reaches a root.
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    int k = int(i);
    for (std::size_t steps = 0; k >= 0; ++steps) {
      if (steps > nodes.size()) r.fail("nodes[" + std::to_string(i) + "]", "its parents form a cycle");
      k = nodes[std::size_t(k)].parent;
    }
  }
  return nodes;
}

// The nodes the scene draws (depth first from its roots, children in order).
std::vector<int> scene_nodes(const Reader& r, const std::vector<GltfNode>& nodes) {
  const auto& model = r.model();
  std::vector<int> roots;
  if (!model.scenes.empty()) {
    const int s = model.defaultScene >= 0 ? model.defaultScene : 0;
    const tinygltf::Scene& scene = r.item(model.scenes, s, "scene", "scene");
    for (int n : scene.nodes) {
      r.item(model.nodes, n, "node", "scenes[" + std::to_string(s) + "].nodes");
      if (nodes[std::size_t(n)].parent >= 0)
        r.fail("scenes[" + std::to_string(s) + "].nodes", "nodes[" + std::to_string(n) + "] is not a root");
      roots.push_back(n);
    }
  } else {
    for (std::size_t i = 0; i < nodes.size(); ++i)
      if (nodes[i].parent < 0) roots.push_back(int(i));
  }
  std::vector<int> order;
  std::vector<int> stack(roots.rbegin(), roots.rend());
  while (!stack.empty()) {
    const int n = stack.back();
    stack.pop_back();
    order.push_back(n);
    const std::vector<int>& kids = model.nodes[std::size_t(n)].children;
    for (auto it = kids.rbegin(); it != kids.rend(); ++it) stack.push_back(*it);
  }
  return order;
}

// ---- primitives ------------------------------------------------------------

std::int64_t triangles_of(const Reader& r, const tinygltf::Primitive& p, const std::string& where) {
  std::size_t count = 0;
  if (p.indices >= 0) {
    count = r.item(r.model().accessors, p.indices, "accessor", where + ".indices").count;
  } else {
    const auto it = p.attributes.find("POSITION");
    if (it == p.attributes.end()) r.fail(where + ".attributes", "no POSITION");
    count = r.item(r.model().accessors, it->second, "accessor", where + ".attributes.POSITION").count;
  }
  switch (p.mode) {
    case TINYGLTF_MODE_TRIANGLES: return std::int64_t(count / 3);
    case TINYGLTF_MODE_TRIANGLE_STRIP:
    case TINYGLTF_MODE_TRIANGLE_FAN: return count >= 3 ? std::int64_t(count - 2) : 0;
    default:
      r.fail(where + ".mode", "mode " + std::to_string(p.mode) +
                                  " (points or lines): accumcl draws triangles only (mode 4, 5 or 6)");
  }
}

std::shared_ptr<const MeshData> read_geometry(const Reader& r, const tinygltf::Primitive& p, const std::string& where,
                                              int uv_set) {
  MeshData d;
  auto attribute = [&](const std::string& key) { auto it = p.attributes.find(key); return it == p.attributes.end() ? -1 : it->second; };
  const int pos = attribute("POSITION");
  if (pos < 0) r.fail(where + ".attributes", "no POSITION");
  const auto positions = r.read(pos, where + ".attributes.POSITION", {TINYGLTF_TYPE_VEC3});
  const std::size_t n = positions.count;
  if (n > std::size_t(std::numeric_limits<std::uint32_t>::max())) r.fail(where, "more vertices than 32-bit indices name");
  d.positions.resize(n);
  for (std::size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) d.positions[i][std::size_t(k)] = float(positions.v[3 * i + std::size_t(k)]);
  auto same_count = [&](const Reader::Values& v, const std::string& key) {
    if (v.count != n)
      r.fail(where + ".attributes." + key, std::to_string(v.count) + " elements for " + std::to_string(n) + " positions");
  };
  if (const int a = attribute("NORMAL"); a >= 0) {
    const auto v = r.read(a, where + ".attributes.NORMAL", {TINYGLTF_TYPE_VEC3});
    same_count(v, "NORMAL");
    d.normals.resize(n);
    for (std::size_t i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k) d.normals[i][std::size_t(k)] = float(v.v[3 * i + std::size_t(k)]);
  }
  // Colours and texture coordinates: float, or normalised unsigned integers (glTF 3.7.2.1).
  auto float_or_normalized = [&](int a, const std::string& key) {
    const tinygltf::Accessor& acc = r.item(r.model().accessors, a, "accessor", where + ".attributes." + key);
    const bool ok = acc.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
                    (acc.normalized && (acc.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                                        acc.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT));
    if (!ok)
      r.fail(where + ".attributes." + key, "componentType " + std::to_string(acc.componentType) +
                                               (acc.normalized ? "" : " not normalized") +
                                               " (expected FLOAT, or normalized UNSIGNED_BYTE or UNSIGNED_SHORT)");
  };
  if (const int a = attribute("COLOR_0"); a >= 0) {
    float_or_normalized(a, "COLOR_0");
    const auto v = r.read(a, where + ".attributes.COLOR_0", {TINYGLTF_TYPE_VEC3, TINYGLTF_TYPE_VEC4});
    same_count(v, "COLOR_0");
    d.colors.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      d.colors[i] = {0, 0, 0, 1};
      for (int k = 0; k < v.width; ++k) d.colors[i][std::size_t(k)] = float(v.v[i * std::size_t(v.width) + std::size_t(k)]);
    }
  }
  const std::string uv_key = "TEXCOORD_" + std::to_string(uv_set);
  if (const int a = attribute(uv_key); a >= 0) {
    float_or_normalized(a, uv_key);
    const auto v = r.read(a, where + ".attributes." + uv_key, {TINYGLTF_TYPE_VEC2});
    same_count(v, uv_key);
    d.uvs.resize(n);
    for (std::size_t i = 0; i < n; ++i) d.uvs[i] = {float(v.v[2 * i]), float(v.v[2 * i + 1])};
  }
  // The vertex order of each triangle, with GL's provoking (last) vertex.
  std::vector<std::uint32_t> idx;
  if (p.indices >= 0) {
    const auto v = r.read(p.indices, where + ".indices", {TINYGLTF_TYPE_SCALAR});
    const int type = r.model().accessors[std::size_t(p.indices)].componentType;
    if (type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      r.fail(where + ".indices", "indices of componentType " + std::to_string(type) + " (expected an unsigned integer type)");
    idx.resize(v.count);
    for (std::size_t i = 0; i < v.count; ++i) {
      if (v.v[i] >= double(n))
        r.fail(where + ".indices", "index " + std::to_string(std::uint64_t(v.v[i])) + " (element " + std::to_string(i) +
                                       ") out of range (" + std::to_string(n) + " vertices)");
      idx[i] = std::uint32_t(v.v[i]);
    }
  } else {
    idx.resize(n);
    for (std::size_t i = 0; i < n; ++i) idx[i] = std::uint32_t(i);
  }
  if (p.mode == TINYGLTF_MODE_TRIANGLES) {
    if (idx.size() % 3 != 0) r.fail(where, std::to_string(idx.size()) + " vertices for TRIANGLES (not a multiple of 3)");
    for (std::size_t i = 0; i + 2 < idx.size(); i += 3) d.triangles.push_back({idx[i], idx[i + 1], idx[i + 2]});
  } else if (p.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (std::size_t i = 0; i + 2 < idx.size(); ++i)
      d.triangles.push_back(i % 2 == 0 ? std::array<std::uint32_t, 3>{idx[i], idx[i + 1], idx[i + 2]}
                                       : std::array<std::uint32_t, 3>{idx[i + 1], idx[i], idx[i + 2]});
  } else {
    for (std::size_t i = 1; i + 1 < idx.size(); ++i) d.triangles.push_back({idx[0], idx[i], idx[i + 1]});
  }
  check_mesh(d, r.name() + ": " + where);
  return std::make_shared<const MeshData>(std::move(d));
}

Wrap wrap_of(const Reader& r, int mode, const std::string& where) {
  if (mode == TINYGLTF_TEXTURE_WRAP_REPEAT) return Wrap::Repeat;
  if (mode == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE) return Wrap::Clamp;
  r.fail(where, mode == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT
                    ? std::string("MIRRORED_REPEAT is not supported (REPEAT or CLAMP_TO_EDGE)")
                    : "unknown wrap mode " + std::to_string(mode));
}

std::shared_ptr<const Texture> read_texture(const Reader& r, int index, const std::string& from) {
  const auto& model = r.model();
  const tinygltf::Texture& t = r.item(model.textures, index, "texture", from);
  const std::string where = "textures[" + std::to_string(index) + "]";
  const tinygltf::Image& image = r.item(model.images, t.source, "image", where + ".source");
  const std::string image_where = "images[" + std::to_string(t.source) + "]";
  Wrap s = Wrap::Repeat, w = Wrap::Repeat;
  if (t.sampler >= 0) {
    const tinygltf::Sampler& sampler = r.item(model.samplers, t.sampler, "sampler", where + ".sampler");
    const std::string sw = "samplers[" + std::to_string(t.sampler) + "]";
    s = wrap_of(r, sampler.wrapS, sw + ".wrapS");
    w = wrap_of(r, sampler.wrapT, sw + ".wrapT");
  }
  if (image.image.empty() || image.width < 1 || image.height < 1)
    r.fail(image_where, image.uri.empty() || image.uri.rfind("data:", 0) == 0
                            ? std::string("cannot read its image")
                            : "cannot read its image \"" + echo(image.uri) + "\"");
  const std::size_t need = std::size_t(image.width) * std::size_t(image.height) * std::size_t(std::max(image.component, 0)) *
                           std::size_t(std::max(image.bits, 0) / 8);
  if (image.image.size() < need) r.fail(image_where, "fewer decoded bytes than its size holds");
  return texture_from_texels(r.name() + ": " + image_where, image.width, image.height, image.component, image.bits,
                             image.image.data(), s, w);
}

// ---- animations and cameras ------------------------------------------------

std::vector<FileAnimation> read_animations(const Reader& r) {
  const auto& model = r.model();
  std::vector<FileAnimation> out;
  for (std::size_t a = 0; a < model.animations.size(); ++a) {
    const tinygltf::Animation& anim = model.animations[a];
    FileAnimation fa;
    fa.name = anim.name;
    std::map<std::pair<int, std::string>, std::size_t> targeted;
    for (std::size_t c = 0; c < anim.channels.size(); ++c) {
      const tinygltf::AnimationChannel& ch = anim.channels[c];
      const std::string where = "animations[" + std::to_string(a) + "].channels[" + std::to_string(c) + "]";
      // Morph target weights: ignored (the meshes are drawn in their base shape).
      if (ch.target_path == "weights") continue;
      AnimationChannel out_ch;
      if (ch.target_path == "translation") out_ch.path = AnimationChannel::Path::Translation;
      else if (ch.target_path == "rotation") out_ch.path = AnimationChannel::Path::Rotation;
      else if (ch.target_path == "scale") out_ch.path = AnimationChannel::Path::Scale;
      else r.fail(where + ".target.path", "unknown path \"" + echo(ch.target_path) + "\"");
      r.item(model.nodes, ch.target_node, "node", where + ".target.node");
      if (!targeted.emplace(std::pair{ch.target_node, ch.target_path}, c).second)
        r.fail(where, "nodes[" + std::to_string(ch.target_node) + "]." + ch.target_path + " is animated twice");
      const tinygltf::AnimationSampler& s =
          r.item(anim.samplers, ch.sampler, "sampler", where + ".sampler");
      const std::string sw = "animations[" + std::to_string(a) + "].samplers[" + std::to_string(ch.sampler) + "]";
      if (s.interpolation == "STEP") out_ch.interpolation = Interpolation::Step;
      else if (s.interpolation == "LINEAR" || s.interpolation.empty()) out_ch.interpolation = Interpolation::Linear;
      else if (s.interpolation == "CUBICSPLINE") out_ch.interpolation = Interpolation::CubicSpline;
      else r.fail(sw + ".interpolation", "unknown interpolation \"" + echo(s.interpolation) + "\" (STEP, LINEAR or CUBICSPLINE)");
      const auto times = r.read(s.input, sw + ".input", {TINYGLTF_TYPE_SCALAR});
      out_ch.times = times.v;
      for (std::size_t k = 1; k < out_ch.times.size(); ++k)
        if (!(out_ch.times[k] > out_ch.times[k - 1]))
          r.fail(sw + ".input", "key times not increasing at key " + std::to_string(k) + " (" +
                                    std::to_string(out_ch.times[k - 1]) + ", then " + std::to_string(out_ch.times[k]) + ")");
      const int width = out_ch.width();
      const auto values = r.read(s.output, sw + ".output", {width == 4 ? TINYGLTF_TYPE_VEC4 : TINYGLTF_TYPE_VEC3});
      const std::size_t per_key = out_ch.interpolation == Interpolation::CubicSpline ? 3 : 1;
      if (values.count != per_key * times.count)
        r.fail(sw + ".output", std::to_string(values.count) + " values for " + std::to_string(times.count) + " keys (expected " +
                                   std::to_string(per_key * times.count) + ")");
      out_ch.values = values.v;
      if (width == 4)  // each key's value (a CUBICSPLINE's tangents may be zero) a rotation
        for (std::size_t k = 0; k < times.count; ++k) {
          const double* q = &out_ch.values[(k * per_key + (per_key == 3 ? 1 : 0)) * 4];
          if (!(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] > 0))
            r.fail(sw + ".output", "key " + std::to_string(k) + ": a zero quaternion is no rotation");
        }
      fa.channels.emplace_back(ch.target_node, std::move(out_ch));
    }
    out.push_back(std::move(fa));
  }
  return out;
}

FileCamera read_camera(const Reader& r, int node) {
  const auto& model = r.model();
  const tinygltf::Node& n = model.nodes[std::size_t(node)];
  const tinygltf::Camera& c = r.item(model.cameras, n.camera, "camera", "nodes[" + std::to_string(node) + "].camera");
  const std::string where = "cameras[" + std::to_string(n.camera) + "]";
  FileCamera f;
  f.node = node;
  f.node_name = n.name;
  f.name = !c.name.empty() ? c.name : !n.name.empty() ? n.name : where;
  auto finite = [&](double v, const char* key) {
    if (!std::isfinite(v)) r.fail(where + "." + key, "not finite");
    return v;
  };
  if (c.type == "perspective") {
    f.camera.type = Projection::Perspective;
    f.camera.yfov = finite(c.perspective.yfov, "perspective.yfov") * 180.0 / M_PI;
    f.camera.near = finite(c.perspective.znear, "perspective.znear");
    f.camera.far = finite(c.perspective.zfar, "perspective.zfar");
    f.infinite = c.perspective.zfar == 0;  // tinygltf's 0: no zfar
  } else if (c.type == "orthographic") {
    f.camera.type = Projection::Orthographic;
    f.camera.xmag = finite(c.orthographic.xmag, "orthographic.xmag");
    f.camera.ymag = finite(c.orthographic.ymag, "orthographic.ymag");
    f.camera.near = finite(c.orthographic.znear, "orthographic.znear");
    f.camera.far = finite(c.orthographic.zfar, "orthographic.zfar");
  } else {
    r.fail(where + ".type", "unknown camera type \"" + echo(c.type) + "\"");
  }
  return f;
}

// An image's width and height from its header, where it is a PNG (IHDR) or
// a JPEG (its SOF marker); nothing for other formats.
std::optional<std::pair<std::int64_t, std::int64_t>> image_size(const unsigned char* b, std::size_t n) {
  auto be = [&](std::size_t at, int bytes) {
    std::int64_t v = 0;
    for (int k = 0; k < bytes; ++k) v = (v << 8) | b[at + std::size_t(k)];
    return v;
  };
  static const unsigned char png[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (n >= 24 && std::memcmp(b, png, 8) == 0 && std::memcmp(b + 12, "IHDR", 4) == 0) return std::pair{be(16, 4), be(20, 4)};
  if (n >= 4 && b[0] == 0xFF && b[1] == 0xD8) {
    for (std::size_t at = 2; at + 9 <= n;) {
      if (b[at] != 0xFF) return std::nullopt;
      const unsigned char marker = b[at + 1];
      if (marker == 0xFF) {
        ++at;
        continue;
      }
      const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
      if (sof) return std::pair{be(at + 7, 2), be(at + 5, 2)};
      at += 2 + std::size_t(be(at + 2, 2));
    }
  }
  return std::nullopt;
}

// tinygltf's own decoder (stb_image) behind the texture bound, checked on the
// header before any pixel is decoded.
bool bounded_image_loader(tinygltf::Image* image, const int index, std::string* err, std::string* warn, int width,
                          int height, const unsigned char* bytes, int size, void* user) {
  if (const auto wh = image_size(bytes, size > 0 ? std::size_t(size) : 0);
      wh && wh->first * wh->second > kMaxTextureTexels) {
    if (err)
      *err += "images[" + std::to_string(index) + "]: " + std::to_string(wh->first) + "x" + std::to_string(wh->second) +
              " texels is beyond the bound of " + std::to_string(kMaxTextureTexels) + " for a texture\n";
    return false;
  }
  return tinygltf::LoadImageData(image, index, err, warn, width, height, bytes, size, user);
}

tinygltf::Model parse_file(const std::string& path, const std::string& name) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw InputError(name + ": no such file");
  char magic[4] = {};
  {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(name + ": cannot open the file");
    in.read(magic, 4);
  }
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(bounded_image_loader, nullptr);
  tinygltf::Model model;
  std::string err, warn;
  bool ok = false;
  try {
    ok = std::memcmp(magic, "glTF", 4) == 0 ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                                            : loader.LoadASCIIFromFile(&model, &err, &warn, path);
  } catch (const std::exception& e) {
    throw InputError(name + ": not a glTF file (" + first_line(e.what()) + ")");
  }
  if (!ok || !err.empty()) {
    std::string why = first_line(err.empty() ? "cannot read the file" : err);
    // nlohmann-json's "[json.exception.out_of_range.406] number overflow ...": the words only.
    if (why.rfind("[json.exception", 0) == 0 && why.find("] ") != std::string::npos) why = why.substr(why.find("] ") + 2);
    throw InputError(name + ": " + why);
  }
  for (const std::string& ext : model.extensionsRequired)
    if (ext != "KHR_materials_unlit")
      throw InputError(name + ": extensionsRequired: " + echo(ext) + " is not supported");
  return model;
}

// A URI's %XX escapes decoded (glTF URIs are URI-encoded file names).
std::string decode_uri(const std::string& uri) {
  std::string out;
  for (std::size_t i = 0; i < uri.size(); ++i) {
    if (uri[i] == '%' && i + 2 < uri.size() && std::isxdigit(static_cast<unsigned char>(uri[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(uri[i + 2]))) {
      out += static_cast<char>(std::stoi(uri.substr(i + 1, 2), nullptr, 16));
      i += 2;
    } else {
      out += uri[i];
    }
  }
  return out;
}

// The file itself and its external buffers and images (World::files).
std::vector<std::string> files_of(const tinygltf::Model& model, const std::string& path) {
  std::vector<std::string> files{path};
  const std::filesystem::path dir = std::filesystem::path(path).parent_path();
  auto add = [&](const std::string& uri) {
    if (uri.empty() || uri.rfind("data:", 0) == 0) return;
    const std::string full = (dir / decode_uri(uri)).string();
    if (std::find(files.begin(), files.end(), full) == files.end()) files.push_back(full);
  };
  for (const tinygltf::Buffer& b : model.buffers) add(b.uri);
  for (const tinygltf::Image& i : model.images) add(i.uri);
  return files;
}

}  // namespace

MeshFile load_gltf(const std::string& path, const std::string& name, std::int64_t max_triangles) {
  const tinygltf::Model model = parse_file(path, name);
  const Reader r(model, name);
  MeshFile file;
  file.files = files_of(model, path);
  file.nodes = read_nodes(r);
  const std::vector<int> order = scene_nodes(r, file.nodes);
  // The bound first, from the accessors' counts.
  std::int64_t triangles = 0;
  for (int node : order) {
    const int mesh = model.nodes[std::size_t(node)].mesh;
    if (mesh < 0) continue;
    const tinygltf::Mesh& m = r.item(model.meshes, mesh, "mesh", "nodes[" + std::to_string(node) + "].mesh");
    for (std::size_t p = 0; p < m.primitives.size(); ++p)
      triangles += triangles_of(r, m.primitives[p], "meshes[" + std::to_string(mesh) + "].primitives[" + std::to_string(p) + "]");
    if (triangles > max_triangles)
      throw InputError(name + ": " + triangle_bound_text(max_triangles));
  }
  std::map<std::pair<int, int>, std::shared_ptr<const MeshData>> geometry;
  std::map<int, std::shared_ptr<const Texture>> textures;
  for (int node : order) {
    const tinygltf::Node& n = model.nodes[std::size_t(node)];
    if (n.camera >= 0) file.cameras.push_back(read_camera(r, node));
    if (n.mesh < 0) continue;
    const tinygltf::Mesh& m = model.meshes[std::size_t(n.mesh)];
    for (std::size_t pi = 0; pi < m.primitives.size(); ++pi) {
      const tinygltf::Primitive& tp = m.primitives[pi];
      const std::string where = "meshes[" + std::to_string(n.mesh) + "].primitives[" + std::to_string(pi) + "]";
      Primitive p;
      p.node = node;
      bool unlit = false;
      int uv_set = 0, texture = -1;
      if (tp.material >= 0) {
        const tinygltf::Material& mat = r.item(model.materials, tp.material, "material", where + ".material");
        const std::string mw = "materials[" + std::to_string(tp.material) + "]";
        const std::vector<double>& f = mat.pbrMetallicRoughness.baseColorFactor;
        if (f.size() != 4) r.fail(mw + ".pbrMetallicRoughness.baseColorFactor", "expected 4 numbers");
        for (std::size_t k = 0; k < 4; ++k) {
          if (!std::isfinite(f[k])) r.fail(mw + ".pbrMetallicRoughness.baseColorFactor", "not finite");
          p.color[k] = float(f[k]);
        }
        // Lit: the base colour as ambient and diffuse (docs/render.md).
        p.material.ambient = p.material.diffuse = {f[0], f[1], f[2]};
        p.material.specular = {0, 0, 0};
        p.material.shininess = 0;
        const std::vector<double>& e = mat.emissiveFactor;
        if (e.size() == 3) {
          for (double v : e)
            if (!std::isfinite(v)) r.fail(mw + ".emissiveFactor", "not finite");
          p.material.emission = {e[0], e[1], e[2]};
        }
        unlit = mat.extensions.count("KHR_materials_unlit") > 0;
        texture = mat.pbrMetallicRoughness.baseColorTexture.index;
        uv_set = mat.pbrMetallicRoughness.baseColorTexture.texCoord;
        if (texture >= 0) {
          auto& t = textures[texture];
          if (!t) t = read_texture(r, texture, mw + ".pbrMetallicRoughness.baseColorTexture");
          p.texture = t;
        }
      }
      auto& g = geometry[{n.mesh, int(pi)}];
      if (!g) g = read_geometry(r, tp, where, uv_set);
      if (p.texture && g->uvs.empty())
        r.fail(where, "a base colour texture without TEXCOORD_" + std::to_string(uv_set));
      p.data = g;
      file.triangles += std::int64_t(g->triangles.size());
      file.primitives.push_back(std::move(p));
      file.marked_unlit.push_back(unlit);
    }
  }
  file.animations = read_animations(r);
  // What is read and left out, said once per file.
  std::size_t targets = 0, weights = 0, skins = 0;
  for (int node : order) {
    const tinygltf::Node& n = model.nodes[std::size_t(node)];
    if (n.skin >= 0 && n.mesh >= 0) ++skins;
    if (n.mesh >= 0)
      for (const tinygltf::Primitive& p : model.meshes[std::size_t(n.mesh)].primitives) targets += p.targets.empty() ? 0 : 1;
  }
  for (const tinygltf::Animation& a : model.animations)
    for (const tinygltf::AnimationChannel& c : a.channels) weights += c.target_path == "weights" ? 1 : 0;
  if (targets + weights > 0)
    file.notes.push_back(name + ": morph targets are not drawn (" + std::to_string(targets) + " primitives with targets, " +
                         std::to_string(weights) + " weights channels ignored): meshes keep their base shape");
  if (skins > 0)
    file.notes.push_back(name + ": skins are not applied (" + std::to_string(skins) +
                         " skinned nodes drawn at their nodes' transforms)");
  if (file.primitives.empty() && file.cameras.empty()) throw InputError(name + ": no meshes in its scene");
  return file;
}

}  // namespace accumcl
