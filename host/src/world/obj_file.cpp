// Wavefront OBJ meshes through tinyobjloader (mesh_files.hpp). tinyobjloader
// skips what it cannot read (a bad index, "nan", a missing .mtl) with at most
// a warning and no line number, so a scan of our own checks the file first
// and names the line; tinyobjloader then reads what the scan passed.
#include "accumcl/error.hpp"
#include "mesh_files.hpp"

#include <tiny_obj_loader.h>

#include <algorithm>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string_view>
#include <unordered_map>

namespace accumcl {
namespace {

namespace fs = std::filesystem;

// The whitespace-separated tokens of `line`, into `out` (reused: no
// allocation per line).
void tokens_of(std::string_view line, std::vector<std::string_view>& out) {
  out.clear();
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t' || line[i] == '\r')) ++i;
    const std::size_t b = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t' && line[i] != '\r') ++i;
    if (i > b) out.push_back(line.substr(b, i - b));
  }
}

// What the scan found, for the bound and for reading the rest.
struct Scan {
  std::int64_t triangles = 0;
  std::vector<std::string> mtl_files;  // as opened
};

class Scanner {
 public:
  Scanner(const std::string& name, const fs::path& dir) : name_(name), dir_(dir) {}

  Scan run(const std::string& text, std::int64_t max_triangles) {
    std::size_t at = 0;
    while (at <= text.size()) {
      std::size_t end = text.find('\n', at);
      if (end == std::string::npos) end = text.size();
      ++line_;
      line(std::string_view(text).substr(at, end - at));
      if (scan_.triangles > max_triangles)
        fail(triangle_bound_text(max_triangles));
      at = end + 1;
    }
    return scan_;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(name_ + ": line " + std::to_string(line_) + ": " + what);
  }

  void line(std::string_view text) {
    if (const std::size_t hash = text.find('#'); hash != std::string_view::npos) text = text.substr(0, hash);
    tokens_of(text, tokens_);
    const std::vector<std::string_view>& t = tokens_;
    if (t.empty()) return;
    if (t[0] == "v") numbers(t, 3, 7, "vertex"), ++vertices_;
    else if (t[0] == "vn") numbers(t, 3, 3, "normal"), ++normals_;
    else if (t[0] == "vt") numbers(t, 1, 3, "texture coordinate"), ++uvs_;
    else if (t[0] == "f") face(t);
    else if (t[0] == "mtllib") mtllib(t);
  }

  void numbers(const std::vector<std::string_view>& t, std::size_t min, std::size_t max, const char* what) {
    const std::size_t n = t.size() - 1;
    if (n < min || n > max)
      fail(std::string(what) + ": " + std::to_string(n) + " numbers (expected " + std::to_string(min) +
           (min == max ? "" : " to " + std::to_string(max)) + ")");
    for (std::size_t i = 1; i < t.size(); ++i) {
      std::string_view s = t[i];
      if (s.size() > 1 && s[0] == '+' && s[1] != '-') s.remove_prefix(1);  // strtod's '+', which from_chars lacks
      double v = 0;
      const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
      if (ec == std::errc::invalid_argument || end != s.data() + s.size())
        fail(std::string(what) + ": '" + echo(std::string(t[i])) + "' is not a number");
      if (ec == std::errc::result_out_of_range || !std::isfinite(v) || std::abs(v) > 3.4028234663852886e38)
        fail(std::string(what) + ": " + echo(std::string(t[i])) + " is not a finite number (of float range)");
    }
  }

  // One index of a corner: 1-based, or negative counting back from the last.
  void index(std::string_view s, std::int64_t count, const char* what, const char* plural) {
    const std::string text(s);
    char* end = nullptr;
    errno = 0;
    const long long i = std::strtoll(text.c_str(), &end, 10);
    if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE)
      fail(std::string(what) + " '" + echo(text) + "' is not an integer");
    const bool ok = i > 0 ? i <= count : i < 0 && -i <= count;
    if (!ok)
      fail(std::string(what) + " " + text + " out of range (" + std::to_string(count) + " " + plural +
           (i == 0 ? "; OBJ counts from 1" : "") + ")");
  }

  void face(const std::vector<std::string_view>& t) {
    if (t.size() < 4) fail("a face of " + std::to_string(t.size() - 1) + " vertices (at least 3)");
    for (std::size_t c = 1; c < t.size(); ++c) {
      std::string_view corner = t[c];
      std::string_view parts[3];
      int n = 0;
      while (n < 3) {
        const std::size_t slash = corner.find('/');
        parts[n++] = corner.substr(0, slash);
        if (slash == std::string_view::npos) break;
        corner = corner.substr(slash + 1);
        if (n == 3) fail("a face corner '" + echo(std::string(t[c])) + "' of more than v/vt/vn");
      }
      index(parts[0], vertices_, "index", "vertices");
      const bool uv = n > 1 && !parts[1].empty(), normal = n > 2 && !parts[2].empty();
      if (n > 1 && parts[1].empty() && n == 2) fail("a face corner '" + echo(std::string(t[c])) + "' with an empty texture index");
      if (uv) index(parts[1], uvs_, "texture coordinate index", "texture coordinates");
      if (normal) index(parts[2], normals_, "normal index", "normals");
      consistent(uv, first_uv_, "texture coordinates");
      consistent(normal, first_normal_, "normals");
    }
    scan_.triangles += static_cast<std::int64_t>(t.size()) - 3;
  }

  // Every face corner has the attribute or none has: which line set the rule.
  struct First {
    bool seen = false;
    bool has = false;
    std::int64_t line = 0;
  };
  void consistent(bool has, First& first, const char* what) {
    if (!first.seen) {
      first = {true, has, line_};
    } else if (first.has != has) {
      fail(std::string("a face corner ") + (has ? "with " : "without ") + what + ", where line " +
           std::to_string(first.line) + "'s " + (has ? "has none" : "has them") + " (give every face corner " +
           what + " or none)");
    }
  }

  void mtllib(const std::vector<std::string_view>& t) {
    if (t.size() < 2) fail("mtllib without a file name");
    for (std::size_t i = 1; i < t.size(); ++i) {
      const fs::path p = dir_ / std::string(t[i]);
      std::error_code ec;
      if (!fs::is_regular_file(p, ec)) fail("mtllib " + echo(std::string(t[i])) + ": no such file");
      if (std::find(scan_.mtl_files.begin(), scan_.mtl_files.end(), p.string()) == scan_.mtl_files.end())
        scan_.mtl_files.push_back(p.string());
    }
  }

  const std::string& name_;
  fs::path dir_;
  Scan scan_;
  std::int64_t line_ = 0;
  std::int64_t vertices_ = 0, normals_ = 0, uvs_ = 0;
  First first_uv_, first_normal_;
  std::vector<std::string_view> tokens_;
};

// An istream over a string without copying it.
class TextBuf final : public std::streambuf {
 public:
  explicit TextBuf(const std::string& text) {
    char* p = const_cast<char*>(text.data());  // read only: get area
    setg(p, p, p + text.size());
  }
};

// .mtl files beside the .obj, opened by name (tinyobjloader's own reader
// splits its directory at ':').
class MtlReader final : public tinyobj::MaterialReader {
 public:
  MtlReader(fs::path dir, const std::string& name) : dir_(std::move(dir)), name_(name) {}
  bool operator()(const std::string& id, std::vector<tinyobj::material_t>* materials,
                  std::map<std::string, int>* map, std::string* warn, std::string* err) override {
    std::ifstream in(dir_ / id);
    if (!in) throw InputError(name_ + ": mtllib " + echo(id) + ": cannot open the file");
    tinyobj::LoadMtl(map, materials, &in, warn, err);
    return true;
  }

 private:
  fs::path dir_;
  const std::string& name_;
};

std::string first_line(const std::string& text) {
  std::string s = text.substr(0, text.find('\n'));
  while (!s.empty() && (s.back() == '\r' || s.back() == ' ' || s.back() == '.')) s.pop_back();
  return s;
}

Material material_of(const tinyobj::material_t& m, const std::string& where, std::vector<std::string>* notes) {
  auto vec = [&](const tinyobj::real_t* v, const char* key) {
    for (int k = 0; k < 3; ++k)
      if (!std::isfinite(v[k])) throw InputError(where + ": " + key + " is not finite");
    return Vec3{double(v[0]), double(v[1]), double(v[2])};
  };
  Material out;
  out.ambient = vec(m.ambient, "Ka");
  out.diffuse = vec(m.diffuse, "Kd");
  out.specular = vec(m.specular, "Ks");
  out.emission = vec(m.emission, "Ke");
  if (!std::isfinite(m.shininess)) throw InputError(where + ": Ns is not finite");
  // MTL's Ns runs to 1000; glMaterial's shininess stops at 128.
  out.shininess = std::clamp(double(m.shininess), 0.0, 128.0);
  if (out.shininess != double(m.shininess) && notes) {
    char ns[32];
    std::snprintf(ns, sizeof ns, "%g", double(m.shininess));
    notes->push_back(where + ": Ns " + ns + " clamped to " + (out.shininess == 0 ? "0" : "128") +
                     " (glMaterial's range)");
  }
  return out;
}

// The file's bytes, one copy (the scan and tinyobjloader both read it).
std::string read_obj_text(const std::string& path, const std::string& name) {
  std::error_code ec;
  if (!fs::exists(path, ec)) throw InputError(name + ": no such file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(name + ": cannot open the file");
  std::error_code size_ec;
  const std::uintmax_t bytes = fs::file_size(path, size_ec);
  std::string text;
  if (!size_ec && bytes > 0) {
    text.resize(static_cast<std::size_t>(bytes));
    in.read(text.data(), static_cast<std::streamsize>(bytes));
    text.resize(static_cast<std::size_t>(in.gcount()));
  }
  if (text.find('\0') != std::string::npos) throw InputError(name + ": not a Wavefront OBJ file (it holds NUL bytes)");
  return text;
}

// What tinyobjloader reads of the text (after our scan passed it).
struct ObjRead {
  tinyobj::attrib_t attrib;
  std::vector<tinyobj::shape_t> shapes;
  std::vector<tinyobj::material_t> materials;
};

ObjRead read_with_tinyobj(const std::string& text, const fs::path& dir, const std::string& name) {
  ObjRead r;
  std::string warn, err;
  TextBuf view(text);
  std::istream stream(&view);
  MtlReader mtl(dir, name);
  const bool ok = tinyobj::LoadObj(&r.attrib, &r.shapes, &r.materials, &warn, &err, &stream, &mtl, true, false);
  if (!ok || !err.empty()) throw InputError(name + ": " + first_line(err.empty() ? "cannot read the file" : err));
  // usemtl naming no material of the .mtl files.
  std::istringstream warnings(warn);
  for (std::string w; std::getline(warnings, w);)
    if (w.find("not found in .mtl") != std::string::npos) {
      const std::size_t a = w.find('\''), b = w.rfind('\'');
      const std::string m = a != std::string::npos && b > a ? w.substr(a + 1, b - a - 1) : w;
      throw InputError(name + ": usemtl " + echo(m) + ": no such material in its .mtl files");
    }
  return r;
}

// One primitive per material, in the order first used; vertices shared
// where a (v, vt, vn) triple repeats.
struct Corner {
  int v, t, n;
  bool operator==(const Corner&) const = default;
};
struct CornerHash {
  std::size_t operator()(const Corner& c) const {
    return std::hash<std::uint64_t>{}((std::uint64_t(std::uint32_t(c.v)) << 32) ^
                                      (std::uint64_t(std::uint32_t(c.t)) * 0x9E3779B97F4A7C15ull) ^
                                      (std::uint64_t(std::uint32_t(c.n)) * 0xC2B2AE3D27D4EB4Full));
  }
};
struct Building {
  int material = -1;
  MeshData data;
  std::unordered_map<Corner, std::uint32_t, CornerHash> index;  // (v, vt, vn) -> vertex
};

// Corner i of a face into b: its vertex, made on first use.
std::uint32_t corner_vertex(const ObjRead& r, const tinyobj::index_t& i, bool colours, Building& b,
                            const std::string& name) {
  const tinyobj::attrib_t& attrib = r.attrib;
  const std::size_t nv = attrib.vertices.size() / 3;
  if (i.vertex_index < 0 || std::size_t(i.vertex_index) >= nv)
    throw InputError(name + ": index " + std::to_string(i.vertex_index + 1) + " out of range (" +
                     std::to_string(nv) + " vertices)");
  auto [slot, added] = b.index.try_emplace(Corner{i.vertex_index, i.texcoord_index, i.normal_index},
                                           std::uint32_t(b.data.positions.size()));
  if (!added) return slot->second;
  const std::size_t v = std::size_t(i.vertex_index);
  b.data.positions.push_back(
      {float(attrib.vertices[3 * v]), float(attrib.vertices[3 * v + 1]), float(attrib.vertices[3 * v + 2])});
  if (colours)
    b.data.colors.push_back(
        {float(attrib.colors[3 * v]), float(attrib.colors[3 * v + 1]), float(attrib.colors[3 * v + 2]), 1.0f});
  if (i.normal_index >= 0) {
    const std::size_t q = std::size_t(i.normal_index);
    b.data.normals.push_back(
        {float(attrib.normals[3 * q]), float(attrib.normals[3 * q + 1]), float(attrib.normals[3 * q + 2])});
  }
  if (i.texcoord_index >= 0) {
    const std::size_t q = std::size_t(i.texcoord_index);
    // OBJ's v counts from the bottom; world.hpp's t from the top row.
    b.data.uvs.push_back({float(attrib.texcoords[2 * q]), 1.0f - float(attrib.texcoords[2 * q + 1])});
  }
  return slot->second;
}

std::vector<Building> build_by_material(const ObjRead& r, const std::string& name) {
  const bool colours = r.attrib.colors.size() == r.attrib.vertices.size() && !r.attrib.colors.empty();
  std::map<int, std::size_t> slot_of;
  std::vector<Building> built;
  for (const tinyobj::shape_t& shape : r.shapes) {
    const tinyobj::mesh_t& m = shape.mesh;
    std::size_t corner = 0;
    for (std::size_t f = 0; f < m.num_face_vertices.size(); ++f) {
      const int fv = m.num_face_vertices[f];
      if (fv != 3) {  // triangulated: never, but keep the indices in step
        corner += static_cast<std::size_t>(fv);
        continue;
      }
      const int mat = f < m.material_ids.size() ? m.material_ids[f] : -1;
      auto [it, fresh] = slot_of.try_emplace(mat, built.size());
      if (fresh) built.emplace_back().material = mat;
      Building& b = built[it->second];
      std::array<std::uint32_t, 3> tri{};
      for (int k = 0; k < 3; ++k) tri[k] = corner_vertex(r, m.indices[corner + k], colours, b, name);
      b.data.triangles.push_back(tri);
      corner += 3;
    }
  }
  return built;
}

}  // namespace

MeshFile load_obj(const std::string& path, const std::string& name, std::int64_t max_triangles) {
  const std::string text = read_obj_text(path, name);
  const fs::path dir = fs::path(path).parent_path();
  const Scan scan = Scanner(name, dir).run(text, max_triangles);
  if (scan.triangles == 0) throw InputError(name + ": no faces (an OBJ mesh needs at least one 'f' line)");
  const ObjRead r = read_with_tinyobj(text, dir, name);
  std::vector<Building> built = build_by_material(r, name);
  const std::vector<tinyobj::material_t>& materials = r.materials;

  MeshFile file;
  file.files.push_back(path);
  file.files.insert(file.files.end(), scan.mtl_files.begin(), scan.mtl_files.end());
  std::map<std::string, std::shared_ptr<Texture>> textures;
  for (Building& b : built) {
    MeshData& d = b.data;
    check_mesh(d, name);
    Primitive p;
    const int mat = b.material;
    if (mat >= 0 && std::size_t(mat) < materials.size()) {
      const tinyobj::material_t& m = materials[std::size_t(mat)];
      const std::string where = name + ": material " + echo(m.name);
      p.material = material_of(m, where, &file.notes);
      p.color = {float(p.material.diffuse[0]), float(p.material.diffuse[1]), float(p.material.diffuse[2]),
                 std::isfinite(m.dissolve) ? std::clamp(float(m.dissolve), 0.0f, 1.0f) : 1.0f};
      if (!m.diffuse_texname.empty()) {
        if (d.uvs.empty())
          throw InputError(where + ": map_Kd " + echo(m.diffuse_texname) +
                           " on faces without texture coordinates");
        const Wrap wrap = m.diffuse_texopt.clamp ? Wrap::Clamp : Wrap::Repeat;
        const std::string key = m.diffuse_texname + (m.diffuse_texopt.clamp ? "#clamp" : "");
        auto& t = textures[key];
        if (!t) {
          const std::string full = (dir / m.diffuse_texname).string();
          t = read_texture(full, name + ": map_Kd " + echo(m.diffuse_texname), wrap, wrap);
          if (std::find(file.files.begin(), file.files.end(), full) == file.files.end()) file.files.push_back(full);
        }
        p.texture = t;
      }
    }
    file.triangles += static_cast<std::int64_t>(d.triangles.size());
    p.data = std::make_shared<const MeshData>(std::move(d));
    file.primitives.push_back(std::move(p));
    file.marked_unlit.push_back(false);
  }
  return file;
}

}  // namespace accumcl
