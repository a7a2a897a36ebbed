// The 3D part of a scene file into a World (scene_world.hpp). Every value is
// checked here, where the JSON path is known; mesh files are read by
// obj_file.cpp and gltf_file.cpp.
#include "scene_world.hpp"

#include "accumcl/error.hpp"
#include "mesh_files.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <optional>

namespace accumcl {
namespace {

using scene_json::json;
using scene_json::Node;

constexpr double kFloatMax = std::numeric_limits<float>::max();

// A number as a person writes it: the shortest text that reads back the same.
std::string text(double v) {
  char buf[32];
  if (v == std::floor(v) && std::abs(v) < 1e15) {
    std::snprintf(buf, sizeof buf, "%.0f", v);
    return buf;
  }
  for (int precision = 1; precision <= 17; ++precision) {
    std::snprintf(buf, sizeof buf, "%.*g", precision, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

Vec3 vec3(const Node& n) {
  const std::array<double, 3> a = n.numbers<3>();
  return {a[0], a[1], a[2]};
}
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double norm(const Vec3& a) { return std::sqrt(dot(a, a)); }

// A non-zero direction (an axis, a spot direction).
Vec3 direction(const Node& n) {
  const Vec3 v = vec3(n);
  if (!(norm(v) > 0)) n.fail("expected a non-zero direction, got [0, 0, 0]");
  return v;
}

Vec3 colour3(const Node& n) {
  const std::array<float, 3> c = n.color();
  return {c[0], c[1], c[2]};
}

double in_range(const Node& n, double lo, double hi) {
  const double v = n.number();
  if (v < lo || v > hi)
    n.fail("expected a number in [" + text(lo) + ", " + text(hi) + "], got " + n.value().dump());
  return v;
}

// One of `names`, as the enum value at the same place.
template <class E>
E choice(const Node& n, std::initializer_list<std::pair<const char*, E>> names) {
  const std::string s = n.string();
  std::string list;
  for (const auto& [name, value] : names) {
    if (s == name) return value;
    list += std::string(list.empty() ? "" : ", ") + name;
  }
  n.fail("unknown value \"" + echo(s) + "\" (expected one of: " + list + ")");
}

Motion3 parse_motion(const Node& n, bool turns) {
  if (turns) n.check_keys({"velocity", "acceleration", "angular_velocity", "axis"});
  else n.check_keys({"velocity", "acceleration"});
  Motion3 m;
  if (n.has("velocity")) m.velocity = vec3(n.at("velocity"));
  if (n.has("acceleration")) m.acceleration = vec3(n.at("acceleration"));
  if (n.has("angular_velocity")) m.angular_velocity = n.at("angular_velocity").number();
  if (n.has("axis")) m.axis = direction(n.at("axis"));
  return m;
}

// ---- camera ---------------------------------------------------------------

struct CameraSpec {
  Camera camera;
  std::optional<std::string> gltf;  // "": the first camera of the scene's glTF files
};

CameraSpec parse_camera(const Node& n) {
  n.check_keys({"type", "yfov", "xmag", "ymag", "near", "far", "position", "target", "up", "aperture", "focus",
                "motion", "gltf"});
  CameraSpec spec;
  Camera& c = spec.camera;
  if (n.has("gltf")) {
    const Node g = n.at("gltf");
    if (g.value().is_boolean() && g.value().get<bool>()) spec.gltf = "";
    else if (g.value().is_string()) spec.gltf = g.string();
    else g.fail("expected true (the first glTF camera) or a camera's name");
    for (const char* key : {"position", "target", "up"})
      if (n.has(key))
        n.at(key).fail("the glTF camera's node places the camera: leave position, target and up out");
  }
  if (n.has("type"))
    c.type = choice<Projection>(n.at("type"), {{"perspective", Projection::Perspective},
                                                {"orthographic", Projection::Orthographic}});
  if (n.has("yfov")) c.yfov = n.at("yfov").number();
  if (n.has("xmag")) c.xmag = n.at("xmag").number();
  if (n.has("ymag")) c.ymag = n.at("ymag").number();
  if (n.has("near")) c.near = n.at("near").number();
  if (n.has("far")) c.far = n.at("far").number();
  if (n.has("position")) c.position = vec3(n.at("position"));
  if (n.has("target")) c.target = vec3(n.at("target"));
  if (n.has("up")) c.up = vec3(n.at("up"));
  if (n.has("aperture")) c.aperture = n.at("aperture").non_negative();
  if (n.has("focus")) c.focus = n.at("focus").positive();
  if (n.has("motion")) c.motion = parse_motion(n.at("motion"), false);
  return spec;
}

// The camera's checks, each naming the key at fault (or the glTF camera
// that gave the value).
void check_camera(const Camera& c, const Node& n, const std::string& from_file) {
  auto fail = [&](const char* key, const std::string& what) {
    if (n.has(key)) n.at(key).fail(what);
    if (!from_file.empty()) n.at("gltf").fail(from_file + ": " + key + ": " + what);
    Node(n.value(), n.child_path(key)).fail(what + " (the default)");
  };
  const bool perspective = c.type == Projection::Perspective;
  if (perspective) {
    for (const char* key : {"xmag", "ymag"})
      if (n.has(key)) n.at(key).fail("only for an orthographic camera (\"type\": \"orthographic\")");
    if (!(c.yfov > 0 && c.yfov < 180))
      fail("yfov", "expected an angle in (0, 180) degrees, got " + text(c.yfov));
    if (!(c.near > 0)) fail("near", "expected near > 0 for a perspective camera, got " + text(c.near));
  } else {
    if (n.has("yfov")) n.at("yfov").fail("only for a perspective camera");
    if (!(c.xmag > 0)) fail("xmag", "expected a positive half width, got " + text(c.xmag));
    if (!(c.ymag > 0)) fail("ymag", "expected a positive half height, got " + text(c.ymag));
    if (c.aperture > 0) n.at("aperture").fail("depth of field needs a perspective camera");
  }
  if (!(c.far > c.near))
    fail("far", "expected far > near (near " + text(c.near) + ", far " + text(c.far) + ")");
  if (!c.camera_to_world) {
    const Vec3 view{c.target[0] - c.position[0], c.target[1] - c.position[1], c.target[2] - c.position[2]};
    if (!(norm(view) > 0)) fail("target", "the target is the camera's position: no direction to look in");
    if (!(norm(c.up) > 0)) fail("up", "expected a non-zero up direction");
    // Parallel within rounding: gluLookAt's side vector would be zero.
    if (!(norm(cross(view, c.up)) > 1e-9 * norm(view) * norm(c.up)))
      fail("up", "up is parallel to the view direction (target - position): no way to tell up");
  }
}

// ---- lights ----------------------------------------------------------------

Light parse_light(const Node& n) {
  n.check_keys({"position", "ambient", "diffuse", "specular", "spot_direction", "spot_exponent", "spot_cutoff",
                "constant_attenuation", "linear_attenuation", "quadratic_attenuation"});
  Light l;
  if (n.has("position")) {
    const std::array<double, 4> p = n.at("position").numbers<4>();
    l.position = {p[0], p[1], p[2], p[3]};
    if (p[3] == 0 && !(norm({p[0], p[1], p[2]}) > 0))
      n.at("position").fail("a directional light (w = 0) needs a non-zero direction");
  }
  if (n.has("ambient")) l.ambient = colour3(n.at("ambient"));
  if (n.has("diffuse")) l.diffuse = colour3(n.at("diffuse"));
  if (n.has("specular")) l.specular = colour3(n.at("specular"));
  // glLight's own ranges (GL_INVALID_VALUE outside).
  if (n.has("spot_exponent")) l.spot_exponent = in_range(n.at("spot_exponent"), 0, 128);
  if (n.has("spot_cutoff")) {
    l.spot_cutoff = n.at("spot_cutoff").number();
    if (!(l.spot_cutoff >= 0 && l.spot_cutoff <= 90) && l.spot_cutoff != 180)
      n.at("spot_cutoff").fail("expected an angle in [0, 90] degrees, or 180 (no spotlight), got " +
                               n.at("spot_cutoff").value().dump());
  }
  if (n.has("spot_direction")) l.spot_direction = direction(n.at("spot_direction"));
  if (n.has("constant_attenuation")) l.constant_attenuation = n.at("constant_attenuation").non_negative();
  if (n.has("linear_attenuation")) l.linear_attenuation = n.at("linear_attenuation").non_negative();
  if (n.has("quadratic_attenuation")) l.quadratic_attenuation = n.at("quadratic_attenuation").non_negative();
  if (l.position[3] != 0 && l.constant_attenuation == 0 && l.linear_attenuation == 0 &&
      l.quadratic_attenuation == 0)
    n.fail("constant, linear and quadratic attenuation are all 0: the light's attenuation 1 / 0 has no value");
  return l;
}

LightModel parse_light_model(const Node& n) {
  n.check_keys({"ambient", "local_viewer", "two_side"});
  LightModel m;
  if (n.has("ambient")) m.ambient = colour3(n.at("ambient"));
  if (n.has("local_viewer")) m.local_viewer = n.at("local_viewer").boolean();
  if (n.has("two_side")) m.two_side = n.at("two_side").boolean();
  return m;
}

Material parse_material(const Node& n) {
  n.check_keys({"ambient", "diffuse", "specular", "shininess", "emission"});
  Material m;
  if (n.has("ambient")) m.ambient = colour3(n.at("ambient"));
  if (n.has("diffuse")) m.diffuse = colour3(n.at("diffuse"));
  if (n.has("specular")) m.specular = colour3(n.at("specular"));
  if (n.has("emission")) m.emission = colour3(n.at("emission"));
  if (n.has("shininess")) m.shininess = in_range(n.at("shininess"), 0, 128);
  return m;
}

// ---- meshes ----------------------------------------------------------------

float float_of(const Node& n) {
  const double v = n.number();
  if (std::abs(v) > kFloatMax) n.fail("beyond float range (at most about 3.4e38 in magnitude)");
  return static_cast<float>(v);
}

// An array of arrays of `min` to `max` numbers, each as floats.
template <std::size_t N>
std::vector<std::array<float, N>> float_rows(const Node& n, std::size_t min, float fill) {
  n.expect_array("an array of arrays of numbers");
  std::vector<std::array<float, N>> out(n.size());
  for (std::size_t i = 0; i < n.size(); ++i) {
    const Node row = n.element(i);
    const std::size_t size = row.size();
    if (!row.value().is_array() || size < min || size > N)
      row.fail("expected an array of " + std::to_string(min) + (min == N ? "" : " or " + std::to_string(N)) +
               " numbers");
    out[i].fill(fill);
    for (std::size_t k = 0; k < size; ++k) out[i][k] = float_of(row.element(k));
  }
  return out;
}

std::shared_ptr<const MeshData> parse_inline_mesh(const Node& n, std::int64_t max_triangles) {
  MeshData d;
  d.positions = float_rows<3>(n.at("positions"), 3, 0.0f);
  if (d.positions.empty()) n.at("positions").fail("expected at least 3 positions");
  const std::size_t count = d.positions.size();
  if (count > std::size_t(std::numeric_limits<std::uint32_t>::max()))
    n.at("positions").fail("more positions than 32-bit indices name");
  if (n.has("indices")) {
    const Node idx = n.at("indices");
    idx.expect_array("an array of [a, b, c] index triples");
    if (std::int64_t(idx.size()) > max_triangles)
      idx.fail(std::to_string(idx.size()) + " triangles is beyond the bound of " + std::to_string(kMaxWorldTriangles) +
               " in a scene");
    for (std::size_t t = 0; t < idx.size(); ++t) {
      const Node tri = idx.element(t);
      if (!tri.value().is_array() || tri.size() != 3) tri.fail("expected an array of 3 indices");
      std::array<std::uint32_t, 3> out{};
      for (std::size_t k = 0; k < 3; ++k) {
        const Node e = tri.element(k);
        const std::int64_t v = e.integer();
        if (v < 0 || std::uint64_t(v) >= count)
          e.fail("index " + std::to_string(v) + " out of range (" + std::to_string(count) + " positions)");
        out[k] = static_cast<std::uint32_t>(v);
      }
      d.triangles.push_back(out);
    }
  } else {
    if (count % 3 != 0)
      n.at("positions").fail(std::to_string(count) + " positions without indices: expected a multiple of 3 (one triangle each three)");
    if (std::int64_t(count / 3) > max_triangles)
      n.at("positions").fail("beyond the bound of " + std::to_string(kMaxWorldTriangles) + " triangles in a scene");
    for (std::size_t i = 0; i < count; i += 3)
      d.triangles.push_back({std::uint32_t(i), std::uint32_t(i + 1), std::uint32_t(i + 2)});
  }
  if (d.triangles.empty()) n.at("indices").fail("expected at least one triangle");
  auto per_position = [&](const char* key, std::size_t size) {
    if (size != count)
      n.at(key).fail("expected one per position: " + std::to_string(size) + " for " + std::to_string(count) +
                     " positions");
  };
  if (n.has("normals")) {
    d.normals = float_rows<3>(n.at("normals"), 3, 0.0f);
    per_position("normals", d.normals.size());
  }
  if (n.has("colors")) {
    d.colors = float_rows<4>(n.at("colors"), 3, 1.0f);
    per_position("colors", d.colors.size());
  }
  if (n.has("uvs")) {
    d.uvs = float_rows<2>(n.at("uvs"), 2, 0.0f);
    per_position("uvs", d.uvs.size());
  }
  return std::make_shared<const MeshData>(std::move(d));
}

std::string lower_extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
  return e;
}

std::string resolve(const std::string& base_dir, const std::string& path) {
  std::filesystem::path p(path);
  if (p.is_relative()) p = std::filesystem::path(base_dir) / p;
  return p.string();
}

std::shared_ptr<const Texture> parse_texture(const Node& n, const std::string& base_dir) {
  std::string path;
  Wrap wrap = Wrap::Repeat;
  if (n.value().is_string()) {
    path = n.string();
  } else {
    n.check_keys({"path", "wrap"});
    path = n.at("path").string();
    if (n.has("wrap")) wrap = choice<Wrap>(n.at("wrap"), {{"repeat", Wrap::Repeat}, {"clamp", Wrap::Clamp}});
  }
  const Node where = n.value().is_string() ? n : n.at("path");
  try {
    return read_texture(resolve(base_dir, path), path, wrap, wrap);
  } catch (const InputError& e) {
    where.fail(e.what());
  }
}

// A glTF camera found in a mesh object, for "camera": {"gltf": ...}.
struct CameraSource {
  FileCamera camera;
  std::size_t mesh = 0;  // World::meshes index
  std::string file;
};

void add_files(std::vector<std::string>& files, const std::vector<std::string>& more) {
  for (const std::string& f : more)
    if (std::find(files.begin(), files.end(), f) == files.end()) files.push_back(f);
}

MeshObject parse_mesh(const Node& n, std::size_t index, const std::string& base_dir, World& world,
                      std::int64_t max_triangles, std::vector<CameraSource>& cameras) {
  n.check_keys({"type", "path", "positions", "indices", "normals", "colors", "uvs", "translation", "rotation",
                "scale", "front_face", "cull", "shading", "material", "color", "texture", "lit", "motion",
                "animation"});
  MeshObject m;
  MeshFile file;
  const bool from_file = n.has("path");
  if (from_file) {
    for (const char* key : {"positions", "indices", "normals", "colors", "uvs"})
      if (n.has(key)) n.at(key).fail("a mesh has either a \"path\" or inline \"positions\", not both");
    const Node p = n.at("path");
    const std::string path = p.string();
    const std::string ext = lower_extension(path);
    try {
      if (ext == ".obj") file = load_obj(resolve(base_dir, path), path, max_triangles);
      else if (ext == ".gltf" || ext == ".glb") file = load_gltf(resolve(base_dir, path), path, max_triangles);
      else p.fail("expected a .obj, .gltf or .glb file, got \"" + echo(path) + "\"");
    } catch (const InputError& e) {
      p.fail(e.what());
    }
    m.name = path;
    add_files(world.files, file.files);
    add_files(world.notes, file.notes);
  } else {
    for (const char* key : {"indices", "normals", "colors", "uvs"})
      if (n.has(key) && !n.has("positions")) n.at(key).fail("inline geometry needs \"positions\"");
    if (!n.has("positions")) n.fail("a mesh needs a \"path\" (.obj, .gltf, .glb) or inline \"positions\"");
    Primitive prim;
    prim.data = parse_inline_mesh(n, max_triangles);
    file.triangles = static_cast<std::int64_t>(prim.data->triangles.size());
    file.primitives.push_back(std::move(prim));
    file.marked_unlit.push_back(false);
    m.name = "objects[" + std::to_string(index) + "]";
  }

  if (n.has("translation")) m.translation = vec3(n.at("translation"));
  if (n.has("rotation")) {
    const std::array<double, 4> r = n.at("rotation").numbers<4>();
    m.rotation_axis = {r[0], r[1], r[2]};
    m.rotation_degrees = r[3];
    if (!(norm(m.rotation_axis) > 0) && r[3] != 0)
      n.at("rotation").fail("expected [ax, ay, az, degrees] with a non-zero axis");
    if (!(norm(m.rotation_axis) > 0)) m.rotation_axis = {0, 1, 0};
  }
  if (n.has("scale")) {
    m.scale = vec3(n.at("scale"));
    if (m.scale[0] == 0 || m.scale[1] == 0 || m.scale[2] == 0)
      n.at("scale").fail("a scale of 0 flattens the mesh and leaves its normals undefined");
  }
  if (n.has("front_face"))
    m.front_face = choice<FrontFace>(n.at("front_face"), {{"ccw", FrontFace::Ccw}, {"cw", FrontFace::Cw}});
  if (n.has("cull"))
    m.cull = choice<FaceCull>(n.at("cull"), {{"none", FaceCull::None},
                                              {"back", FaceCull::Back},
                                              {"front", FaceCull::Front},
                                              {"front_and_back", FaceCull::FrontAndBack}});
  if (n.has("shading"))
    m.shading = choice<Shading>(n.at("shading"), {{"smooth", Shading::Smooth}, {"flat", Shading::Flat}});
  if (n.has("motion")) m.motion = parse_motion(n.at("motion"), true);

  // The glTF hierarchy and the animation that moves it.
  if (n.has("animation") && (!from_file || file.nodes.empty()))
    n.at("animation").fail("only a glTF mesh has animations");
  if (!file.nodes.empty()) {
    std::vector<GltfNode> nodes = file.nodes;
    std::optional<std::size_t> pick;
    if (!file.animations.empty()) pick = 0;
    if (n.has("animation")) {
      const Node a = n.at("animation");
      if (a.value().is_boolean() && !a.value().get<bool>()) {
        pick.reset();
      } else if (a.value().is_string()) {
        const std::string want = a.string();
        pick.reset();
        for (std::size_t i = 0; i < file.animations.size() && !pick; ++i)
          if (file.animations[i].name == want) pick = i;
        if (!pick) a.fail("no animation named \"" + echo(want) + "\" in " + m.name);
      } else {
        const std::int64_t i = a.integer();
        if (i < 0 || std::size_t(i) >= file.animations.size())
          a.fail("animation " + std::to_string(i) + " out of range (" + std::to_string(file.animations.size()) +
                 " in " + m.name + ")");
        pick = std::size_t(i);
      }
    }
    if (pick)
      for (const auto& [node, channel] : file.animations[*pick].channels) nodes[std::size_t(node)].channels.push_back(channel);
    m.nodes = std::make_shared<const std::vector<GltfNode>>(std::move(nodes));
  }

  // How each primitive is coloured (docs/render.md, "Lighting").
  std::optional<Material> material;
  if (n.has("material")) material = parse_material(n.at("material"));
  std::optional<std::array<float, 3>> colour;
  if (n.has("color")) colour = n.at("color").color();
  std::shared_ptr<const Texture> texture;
  if (n.has("texture")) {
    texture = parse_texture(n.at("texture"), base_dir);
    const Node t = n.at("texture");
    add_files(world.files, {resolve(base_dir, t.value().is_string() ? t.string() : t.at("path").string())});
  }
  for (std::size_t i = 0; i < file.primitives.size(); ++i) {
    Primitive& p = file.primitives[i];
    p.lit = !world.lights.empty() && !file.marked_unlit[i];
    if (n.has("lit")) p.lit = n.at("lit").boolean();
    if (material) p.material = *material;
    if (colour) p.color = {(*colour)[0], (*colour)[1], (*colour)[2], 1.0f};
    if (texture) {
      if (p.data->uvs.empty())
        n.at("texture").fail(m.name + (file.primitives.size() > 1 ? " (primitive " + std::to_string(i) + ")" : "") +
                             " has no texture coordinates (uvs) to map a texture with");
      p.texture = texture;
    }
    m.primitives.push_back(std::move(p));
  }
  for (const FileCamera& c : file.cameras) cameras.push_back({c, index, m.name});
  return m;
}

// The world matrix of node `i` at rest (no animation).
Mat4 rest_world(const std::vector<GltfNode>& nodes, int i) {
  Mat4 m = Mat4::identity();
  for (int k = i; k >= 0; k = nodes[std::size_t(k)].parent) {
    GltfNode still = nodes[std::size_t(k)];
    still.channels.clear();
    m = still.local_at(0) * m;
  }
  return m;
}

// "camera": {"gltf": ...}: the named (or first) camera of the meshes' files,
// placed by its node and its mesh object at rest.
// Returns "FILE: camera \"NAME\"" for messages about its values.
std::string resolve_gltf_camera(Camera& c, const Node& n, const std::string& want, const World& world,
                                const std::vector<CameraSource>& cameras) {
  const CameraSource* found = nullptr;
  for (const CameraSource& s : cameras)
    if (want.empty() || s.camera.name == want || s.camera.node_name == want) {
      found = &s;
      break;
    }
  const Node g = n.at("gltf");
  if (!found)
    g.fail(want.empty() ? "no glTF camera in the scene's meshes"
                        : "no glTF camera or camera node named \"" + echo(want) + "\" in the scene's meshes");
  const Camera& f = found->camera.camera;
  if (n.has("type") && c.type != f.type)
    n.at("type").fail("the glTF camera \"" + found->camera.name + "\" is " +
                      (f.type == Projection::Perspective ? "perspective" : "orthographic"));
  c.type = f.type;
  // Keys the scene gives win over the file's values.
  if (!n.has("yfov")) c.yfov = f.yfov;
  if (!n.has("xmag")) c.xmag = f.xmag;
  if (!n.has("ymag")) c.ymag = f.ymag;
  if (!n.has("near")) c.near = f.near;
  // A perspective camera without zfar: glTF's infinite projection (the
  // vertex stage takes far = inf as the limit), unless the scene gives far.
  if (!n.has("far")) c.far = found->camera.infinite ? std::numeric_limits<double>::infinity() : f.far;
  const MeshObject& mesh = world.meshes[found->mesh];
  const Mat4 object = translate(mesh.translation) * rotate(mesh.rotation_axis, mesh.rotation_degrees) * scale(mesh.scale);
  const Mat4 to_world = object * rest_world(*mesh.nodes, found->camera.node);
  for (double v : to_world.m)
    if (!std::isfinite(v)) g.fail(found->file + ": camera \"" + found->camera.name + "\": its node's matrix is not finite");
  const Vec3 x{to_world.at(0, 0), to_world.at(1, 0), to_world.at(2, 0)};
  const Vec3 y{to_world.at(0, 1), to_world.at(1, 1), to_world.at(2, 1)};
  const Vec3 z{to_world.at(0, 2), to_world.at(1, 2), to_world.at(2, 2)};
  if (!(std::abs(dot(cross(x, y), z)) > 1e-12))
    g.fail(found->file + ": camera \"" + found->camera.name + "\": its node's matrix is singular");
  c.camera_to_world = to_world;
  return found->file + ": camera \"" + found->camera.name + "\"";
}

}  // namespace

std::shared_ptr<const World> parse_world(const Node& root, const std::string& base_dir) {
  auto world = std::make_shared<World>();
  const Node cam = root.at("camera");
  cam.expect_object();
  CameraSpec spec = parse_camera(cam);
  if (root.has("light_model")) world->light_model = parse_light_model(root.at("light_model"));
  if (root.has("lights")) {
    const Node lights = root.at("lights");
    lights.expect_array("an array of lights");
    if (lights.size() > std::size_t(kMaxLights))
      lights.fail(std::to_string(lights.size()) + " lights: at most " + std::to_string(kMaxLights) +
                  " (GL_MAX_LIGHTS)");
    for (std::size_t i = 0; i < lights.size(); ++i) world->lights.push_back(parse_light(lights.element(i)));
  }
  if (root.has("fps")) world->fps = root.at("fps").positive();

  const Node objs = root.at("objects");
  objs.expect_array("an array of objects");
  std::vector<CameraSource> cameras;
  std::int64_t triangles = 0;
  for (std::size_t i = 0; i < objs.size(); ++i) {
    const Node o = objs.element(i);
    o.expect_object();
    const std::string type = o.at("type").string();
    if (type != "mesh")
      o.at("type").fail("\"" + echo(type) + "\" is " +
                        "not an object type of a 3D scene (one with a \"camera\" key): it draws \"mesh\" objects only");
    MeshObject m = parse_mesh(o, i, base_dir, *world, kMaxWorldTriangles - triangles, cameras);
    for (const Primitive& p : m.primitives) triangles += static_cast<std::int64_t>(p.data->triangles.size());
    if (triangles > kMaxWorldTriangles)
      o.fail(std::to_string(triangles) + " triangles in all is beyond the bound of " +
             std::to_string(kMaxWorldTriangles) + " in a scene");
    world->meshes.push_back(std::move(m));
  }
  std::string from_file;
  if (spec.gltf) {
    from_file = resolve_gltf_camera(spec.camera, cam, *spec.gltf, *world, cameras);
  }
  check_camera(spec.camera, cam, from_file);
  world->camera = spec.camera;
  return world;
}

}  // namespace accumcl
