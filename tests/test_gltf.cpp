// glTF 2.0 meshes in 3D scenes, from files this test writes (.gltf with
// base64 data URIs, .glb, a PNG texture through write_image): the node
// hierarchy, TRS and matrices, primitives of every index type and mode,
// vertex colours, base colour factor and texture, KHR_materials_unlit,
// cameras, and animation channels of each interpolation against poses
// computed by hand; every bad file refused on one line naming the file and
// the element.
#include "accumcl/error.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/scene.hpp"
#include "cli_runner.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <numbers>
#include <string>
#include <vector>

namespace accumcl {
namespace {

using json = nlohmann::json;
using V3 = std::array<float, 3>;
using Tri = std::array<std::uint32_t, 3>;
constexpr int kFloat = 5126, kUByte = 5121, kUShort = 5123, kUInt = 5125;

std::string base64(const std::vector<std::uint8_t>& bytes) {
  static const char* digits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (std::size_t i = 0; i < bytes.size(); i += 3) {
    const std::uint32_t n = (std::uint32_t(bytes[i]) << 16) | (i + 1 < bytes.size() ? std::uint32_t(bytes[i + 1]) << 8 : 0) |
                            (i + 2 < bytes.size() ? std::uint32_t(bytes[i + 2]) : 0);
    out += digits[(n >> 18) & 63];
    out += digits[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? digits[(n >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? digits[n & 63] : '=';
  }
  return out;
}

// A glTF document and its one binary buffer, built element by element.
struct Gltf {
  json doc = {{"asset", {{"version", "2.0"}}}};
  std::vector<std::uint8_t> bin;
  std::pair<std::string, std::string> raw;  // text replaced in the written JSON (a number JSON cannot carry)

  int add(const char* list, json item) {
    doc[list].push_back(std::move(item));
    return int(doc[list].size()) - 1;
  }
  int view(const void* data, std::size_t bytes) {
    while (bin.size() % 4) bin.push_back(0);
    const std::size_t at = bin.size();
    bin.insert(bin.end(), static_cast<const std::uint8_t*>(data), static_cast<const std::uint8_t*>(data) + bytes);
    return add("bufferViews", {{"buffer", 0}, {"byteOffset", at}, {"byteLength", bytes}});
  }
  template <class T>
  int accessor(const std::vector<T>& v, int component, const char* type, int width, bool normalized = false) {
    const int bv = view(v.data(), v.size() * sizeof(T));
    json a = {{"bufferView", bv}, {"componentType", component}, {"count", v.size() / std::size_t(width)}, {"type", type}};
    if (normalized) a["normalized"] = true;
    return add("accessors", a);
  }
  int vec3(const std::vector<float>& v) { return accessor(v, kFloat, "VEC3", 3); }
  int scalars(const std::vector<float>& v) { return accessor(v, kFloat, "SCALAR", 1); }
  // A primitive of positions and indices (as `Index`) in a new mesh.
  template <class Index>
  int triangle_mesh(const std::vector<float>& positions, const std::vector<Index>& indices, int component,
                    json extra = json::object()) {
    json p = {{"attributes", {{"POSITION", vec3(positions)}}}, {"indices", accessor(indices, component, "SCALAR", 1)}};
    p.update(extra);
    return add("meshes", {{"primitives", json::array({p})}});
  }
  void scene(std::vector<int> roots) { doc["scenes"] = json::array({{{"nodes", roots}}}); doc["scene"] = 0; }

  std::string write_gltf(const std::string& path) {
    json d = doc;
    if (!bin.empty())
      d["buffers"] = json::array({{{"byteLength", bin.size()}, {"uri", "data:application/octet-stream;base64," + base64(bin)}}});
    std::string text = d.dump();
    if (!raw.first.empty()) text.replace(text.find(raw.first), raw.first.size(), raw.second);
    std::ofstream(path) << text;
    return path;
  }
  std::string write_glb(const std::string& path) {
    json d = doc;
    d["buffers"] = json::array({{{"byteLength", bin.size()}}});
    std::string text = d.dump();
    while (text.size() % 4) text += ' ';
    std::vector<std::uint8_t> b = bin;
    while (b.size() % 4) b.push_back(0);
    std::string out = "glTF";
    auto u32 = [&](std::uint32_t v) { out.append(reinterpret_cast<const char*>(&v), 4); };
    u32(2);
    u32(std::uint32_t(12 + 8 + text.size() + 8 + b.size()));
    u32(std::uint32_t(text.size()));
    u32(0x4E4F534A);  // JSON
    out += text;
    u32(std::uint32_t(b.size()));
    u32(0x004E4942);  // BIN
    out.append(reinterpret_cast<const char*>(b.data()), b.size());
    std::ofstream(path, std::ios::binary) << out;
    return path;
  }
};

const std::vector<float> kTriangle = {0, 0, 0, 1, 0, 0, 0, 1, 0};

// A scene with the mesh file `file` (in dir) as objects[0].
Scene scene_of(const std::string& dir, const std::string& file, const std::string& root = "",
               const std::string& object = "", const std::string& camera = "{}") {
  std::ofstream(dir + "/s.json") << R"({"width": 32, "height": 16, "camera": )" << camera << root
                                 << R"(, "objects": [{"type": "mesh", "path": ")" << file << "\"" << object << "}]}";
  return load_scene(dir + "/s.json");
}

Vec4 apply(const Mat4& m, double x, double y, double z) { return m * Vec4{x, y, z, 1}; }

// Key values are stored as floats: sqrt(1/2) in a quaternion is 5e-9 off.
void expect_point(const Vec4& got, const Vec3& want, const char* what, double tol = 1e-9) {
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(got[k], want[k], tol) << what << ", component " << k;
}

TEST(Gltf, NodeHierarchyTrsAndMatrix) {
  const std::string dir = testing::temp_dir("gltf_nodes");
  Gltf g;
  const int m8 = g.triangle_mesh(kTriangle, std::vector<std::uint8_t>{0, 1, 2}, kUByte);
  const int m16 = g.triangle_mesh(kTriangle, std::vector<std::uint16_t>{2, 1, 0}, kUShort);
  const int m32 = g.triangle_mesh(kTriangle, std::vector<std::uint32_t>{1, 2, 0}, kUInt);
  const double h = std::sqrt(0.5);
  // root: T(1, 2, 3); child: R(90 deg about z), mesh m8; a second child: a
  // matrix (scale 2, translate x by 5), mesh m16; a grandchild of the
  // first with scale 3, mesh m32.
  g.add("nodes", {{"translation", {1, 2, 3}}, {"children", {1, 2}}});
  g.add("nodes", {{"rotation", {0, 0, h, h}}, {"mesh", m8}, {"children", {3}}});
  g.add("nodes", {{"matrix", {2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 5, 0, 0, 1}}, {"mesh", m16}});
  g.add("nodes", {{"scale", {3, 3, 3}}, {"mesh", m32}});
  g.add("nodes", {{"mesh", m8}});  // not in the scene: not drawn
  g.scene({0});
  g.write_gltf(dir + "/m.gltf");
  const Scene s = scene_of(dir, "m.gltf", "", R"(, "translation": [10, 0, 0])");
  const MeshObject& o = s.world->meshes[0];
  ASSERT_TRUE(o.nodes);
  ASSERT_EQ(o.nodes->size(), 5u);
  EXPECT_EQ((*o.nodes)[0].parent, -1);
  EXPECT_EQ((*o.nodes)[1].parent, 0);
  EXPECT_EQ((*o.nodes)[2].parent, 0);
  EXPECT_EQ((*o.nodes)[3].parent, 1);
  ASSERT_EQ(o.primitives.size(), 3u);  // depth first: nodes 1, 3, 2
  EXPECT_EQ(o.primitives[0].node, 1);
  EXPECT_EQ(o.primitives[1].node, 3);
  EXPECT_EQ(o.primitives[2].node, 2);
  EXPECT_EQ(o.primitives[0].data->triangles, (std::vector<Tri>{{0, 1, 2}}));
  EXPECT_EQ(o.primitives[1].data->triangles, (std::vector<Tri>{{1, 2, 0}}));
  EXPECT_EQ(o.primitives[2].data->triangles, (std::vector<Tri>{{2, 1, 0}}));
  // (1, 0, 0) of each mesh, by hand: object T(10, 0, 0) * T(1, 2, 3) * node.
  expect_point(apply(o.model_at(0, 0, 24), 1, 0, 0), {11, 3, 3}, "R90z: x -> y");
  expect_point(apply(o.model_at(1, 0, 24), 1, 0, 0), {11, 5, 3}, "R90z * S3: x -> 3y");
  expect_point(apply(o.model_at(2, 0, 24), 1, 0, 0), {18, 2, 3}, "matrix: 2x + 5");
  EXPECT_FALSE(o.moves());
  EXPECT_EQ(s.world->triangles(), 3);
  EXPECT_TRUE(s.world->notes.empty());
  // The same file as .glb.
  g.write_glb(dir + "/m.glb");
  const Scene b = scene_of(dir, "m.glb");
  ASSERT_EQ(b.world->meshes[0].primitives.size(), 3u);
  EXPECT_EQ(b.world->meshes[0].primitives[2].data->positions, o.primitives[2].data->positions);
  expect_point(apply(b.world->meshes[0].model_at(2, 0, 24), 0, 1, 0), {6, 4, 3}, "glb matrix: T(1, 2, 3) (2y + 5x)");
}

TEST(Gltf, AttributesModesAndColours) {
  const std::string dir = testing::temp_dir("gltf_attributes");
  Gltf g;
  const std::vector<float> quad = {0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0};
  json attrs = {{"POSITION", g.vec3(quad)},
                {"NORMAL", g.vec3({0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1})},
                {"COLOR_0", g.accessor(std::vector<std::uint8_t>{255, 0, 51, 255, 0, 255, 0, 128, 0, 0, 255, 0, 255, 255, 255, 255},
                                       kUByte, "VEC4", 4, true)},
                {"TEXCOORD_0", g.accessor(std::vector<float>{0, 0, 1, 0, 0, 1, 1, 1}, kFloat, "VEC2", 2)}};
  const int strip = g.add("meshes", {{"primitives", {{{"attributes", attrs}, {"mode", 5}}}}});
  json fan_attrs = {{"POSITION", attrs["POSITION"]}, {"COLOR_0", g.vec3({1, 0, 0, 0, 1, 0, 0, 0, 1, 0.5, 0.5, 0.5})}};
  const int fan = g.add("meshes", {{"primitives", {{{"attributes", fan_attrs}, {"mode", 6}}}}});
  const int plain = g.add("meshes", {{"primitives", {{{"attributes", {{"POSITION", g.vec3(kTriangle)}}}}}}});
  g.add("nodes", {{"mesh", strip}});
  g.add("nodes", {{"mesh", fan}});
  g.add("nodes", {{"mesh", plain}});
  g.scene({0, 1, 2});
  g.write_gltf(dir + "/m.gltf");
  const Scene s = scene_of(dir, "m.gltf");
  const MeshObject& o = s.world->meshes[0];
  ASSERT_EQ(o.primitives.size(), 3u);
  const MeshData& d = *o.primitives[0].data;
  // TRIANGLE_STRIP 0 1 2 3: (0 1 2), then (2 1 3), GL's order with the last vertex provoking.
  EXPECT_EQ(d.triangles, (std::vector<Tri>{{0, 1, 2}, {2, 1, 3}}));
  ASSERT_EQ(d.colors.size(), 4u);
  EXPECT_EQ(d.colors[0][0], 1.0f);
  EXPECT_FLOAT_EQ(d.colors[0][2], 0.2f);  // 51 / 255
  EXPECT_FLOAT_EQ(d.colors[1][3], 128 / 255.0f);
  EXPECT_EQ(d.normals[3], (V3{0, 0, 1}));
  EXPECT_EQ(d.uvs[3], (std::array<float, 2>{1, 1}));  // as stored: glTF's t = 0 is the top row already
  const MeshData& f = *o.primitives[1].data;
  // TRIANGLE_FAN 0 1 2 3: (0 1 2), (0 2 3).
  EXPECT_EQ(f.triangles, (std::vector<Tri>{{0, 1, 2}, {0, 2, 3}}));
  EXPECT_EQ(f.colors[3], (std::array<float, 4>{0.5f, 0.5f, 0.5f, 1}));  // VEC3: alpha 1
  // No indices, TRIANGLES: the vertices in threes; no normals (the vertex stage takes the face's).
  EXPECT_EQ(o.primitives[2].data->triangles, (std::vector<Tri>{{0, 1, 2}}));
  EXPECT_TRUE(o.primitives[2].data->normals.empty());
  EXPECT_TRUE(o.primitives[2].data->colors.empty());
}

TEST(Gltf, MaterialsTexturesAndUnlit) {
  const std::string dir = testing::temp_dir("gltf_materials");
  Image tex(2, 1, 4);
  tex.at(0, 0, 0) = 1.0f;
  tex.at(0, 0, 3) = 1.0f;
  tex.at(1, 0, 1) = 1.0f;
  tex.at(1, 0, 3) = 51 / 255.0f;
  write_image(dir + "/tex.png", tex);
  Gltf g;
  const int pos = g.vec3(kTriangle);
  const int uv = g.accessor(std::vector<float>{0, 0, 1, 0, 0, 1}, kFloat, "VEC2", 2);
  g.add("images", {{"uri", "tex.png"}});
  g.add("samplers", {{"wrapS", 33071}, {"wrapT", 10497}});
  g.add("textures", {{"source", 0}, {"sampler", 0}});
  g.add("materials", {{"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.25, 1, 0.75}}, {"baseColorTexture", {{"index", 0}}}}},
                      {"emissiveFactor", {0, 0.5, 0}}});
  g.add("materials", {{"pbrMetallicRoughness", {{"baseColorFactor", {0, 1, 0, 1}}}}, {"extensions", {{"KHR_materials_unlit", json::object()}}}});
  json prims = json::array({{{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv}}}, {"material", 0}},
                            {{"attributes", {{"POSITION", pos}}}, {"material", 1}},
                            {{"attributes", {{"POSITION", pos}}}}});
  g.add("meshes", {{"primitives", prims}});
  g.add("nodes", {{"mesh", 0}});
  g.scene({0});
  g.doc["extensionsUsed"] = {"KHR_materials_unlit"};
  g.write_gltf(dir + "/m.gltf");

  const Scene lit = scene_of(dir, "m.gltf", R"(, "lights": [{}])");
  // The files read: the glTF and its external image (the buffer is a data URI).
  EXPECT_EQ(lit.world->files, (std::vector<std::string>{dir + "/m.gltf", dir + "/tex.png"}));
  const MeshObject& o = lit.world->meshes[0];
  ASSERT_EQ(o.primitives.size(), 3u);
  const Primitive& a = o.primitives[0];
  EXPECT_TRUE(a.lit);  // lights, no KHR_materials_unlit: lit with the base colour as ambient and diffuse
  EXPECT_EQ(a.material.ambient, (Vec3{0.5, 0.25, 1}));
  EXPECT_EQ(a.material.diffuse, (Vec3{0.5, 0.25, 1}));
  EXPECT_EQ(a.material.specular, (Vec3{0, 0, 0}));
  EXPECT_EQ(a.material.emission, (Vec3{0, 0.5, 0}));
  EXPECT_EQ(a.color, (std::array<float, 4>{0.5f, 0.25f, 1, 0.75f}));
  ASSERT_TRUE(a.texture);
  EXPECT_EQ(a.texture->width, 2);
  EXPECT_EQ(a.texture->height, 1);
  EXPECT_EQ(a.texture->wrap_s, Wrap::Clamp);
  EXPECT_EQ(a.texture->wrap_t, Wrap::Repeat);
  EXPECT_EQ(a.texture->texels[0], (std::array<float, 4>{1, 0, 0, 1}));
  EXPECT_EQ(a.texture->texels[1][1], 1.0f);
  EXPECT_FLOAT_EQ(a.texture->texels[1][3], 51 / 255.0f);
  EXPECT_FALSE(o.primitives[1].lit);  // KHR_materials_unlit
  EXPECT_EQ(o.primitives[1].color, (std::array<float, 4>{0, 1, 0, 1}));
  const Primitive& none = o.primitives[2];
  EXPECT_TRUE(none.lit);
  EXPECT_DOUBLE_EQ(none.material.diffuse[0], 0.8);  // no material: GL's default
  EXPECT_EQ(none.color, (std::array<float, 4>{1, 1, 1, 1}));
  // Without lights everything is unlit in its base colour.
  const Scene dark = scene_of(dir, "m.gltf");
  for (const Primitive& p : dark.world->meshes[0].primitives) EXPECT_FALSE(p.lit);
  // "lit": true overrides KHR_materials_unlit too.
  EXPECT_TRUE(scene_of(dir, "m.gltf", R"(, "lights": [{}])", R"(, "lit": true)").world->meshes[0].primitives[1].lit);
}

TEST(Gltf, Cameras) {
  const std::string dir = testing::temp_dir("gltf_cameras");
  Gltf g;
  g.triangle_mesh(kTriangle, std::vector<std::uint8_t>{0, 1, 2}, kUByte);
  g.add("cameras", {{"type", "perspective"}, {"name", "front"},
                    {"perspective", {{"yfov", 0.5}, {"znear", 0.1}, {"zfar", 50}, {"aspectRatio", 2}}}});
  g.add("cameras", {{"type", "orthographic"}, {"name", "top"},
                    {"orthographic", {{"xmag", 4}, {"ymag", 2}, {"znear", 0.5}, {"zfar", 20}}}});
  g.add("cameras", {{"type", "perspective"}, {"perspective", {{"yfov", 1}, {"znear", 1}}}});  // no zfar
  const double h = std::sqrt(0.5);
  g.add("nodes", {{"mesh", 0}});
  g.add("nodes", {{"camera", 0}, {"translation", {0, 0, 5}}});
  // Looking down from y = 10: -z of the camera turned to -y (R(-90 deg) about x).
  g.add("nodes", {{"camera", 1}, {"translation", {0, 10, 0}}, {"rotation", {-h, 0, 0, h}}});
  g.add("nodes", {{"camera", 2}, {"name", "wide"}});
  g.scene({0, 1, 2, 3});
  g.write_gltf(dir + "/m.gltf");
  const Scene s = scene_of(dir, "m.gltf", "", R"(, "translation": [1, 0, 0])", R"({"gltf": true, "aperture": 0.1, "focus": 5})");
  const Camera& c = s.world->camera;
  EXPECT_EQ(c.type, Projection::Perspective);
  EXPECT_NEAR(c.yfov, 0.5 * 180 / std::numbers::pi, 1e-12);
  EXPECT_DOUBLE_EQ(c.near, 0.1);
  EXPECT_DOUBLE_EQ(c.far, 50);
  EXPECT_EQ(c.aperture, 0.1);  // the scene's own keys stay
  ASSERT_TRUE(c.camera_to_world);
  // Its node at (0, 0, 5) in a model placed at (1, 0, 0): the eye at (1, 0, 5) looking down -z.
  expect_point(apply(*c.camera_to_world, 0, 0, 0), {1, 0, 5}, "eye");
  expect_point(apply(c.view_at(0), 1, 0, 0), {0, 0, -5}, "the model's origin 5 ahead");

  const Scene t = scene_of(dir, "m.gltf", "", "", R"({"gltf": "top"})");
  EXPECT_EQ(t.world->camera.type, Projection::Orthographic);
  EXPECT_EQ(t.world->camera.xmag, 4);
  EXPECT_EQ(t.world->camera.ymag, 2);
  EXPECT_EQ(t.world->camera.far, 20);
  expect_point(apply(t.world->camera.view_at(0), 0, 0, 0), {0, 0, -10}, "top: the origin 10 below");
  // A scene key beside "gltf" wins: far for the camera without zfar (named by its node).
  const Scene w = scene_of(dir, "m.gltf", "", "", R"({"gltf": "wide", "far": 30})");
  EXPECT_EQ(w.world->camera.far, 30);
  EXPECT_NEAR(w.world->camera.yfov, 180 / std::numbers::pi, 1e-12);
  auto error = [&](const std::string& camera) {
    try {
      scene_of(dir, "m.gltf", "", "", camera);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  // Without zfar and without far: glTF's infinite projection.
  EXPECT_EQ(scene_of(dir, "m.gltf", "", "", R"({"gltf": "wide"})").world->camera.far, std::numeric_limits<double>::infinity());
  EXPECT_NE(error(R"({"gltf": "back"})").find("camera.gltf: no glTF camera or camera node named \"back\""), std::string::npos);
  EXPECT_NE(error(R"({"gltf": true, "position": [0, 0, 1]})").find("camera.position: the glTF camera's node places the camera"),
            std::string::npos);
  EXPECT_NE(error(R"({"gltf": "top", "type": "perspective"})").find("camera.type: the glTF camera \"top\" is orthographic"),
            std::string::npos);
  EXPECT_NE(error(R"({"gltf": true, "near": 60})").find("camera.gltf: m.gltf: camera \"front\": far: expected far > near (near 60, far 50)"), std::string::npos)
      << error(R"({"gltf": true, "near": 60})");
}

TEST(Gltf, AnimationChannelsAgainstHandComputedPoses) {
  const std::string dir = testing::temp_dir("gltf_animation");
  Gltf g;
  g.triangle_mesh(kTriangle, std::vector<std::uint8_t>{0, 1, 2}, kUByte);
  // Node 0: LINEAR translation (0,0,0) -> (2,0,0) over [0, 1] s, and LINEAR
  // rotation identity -> 90 deg about z. Node 1 (child): STEP scale
  // 1 -> 3 at 1 s. Node 2: CUBICSPLINE translation over [0, 2] s: x from 0
  // (out-tangent 1) to 1 (in-tangent 0).
  const double h = std::sqrt(0.5);
  const int t01 = g.scalars({0, 1});
  const int t02 = g.scalars({0, 2});
  const int lin = g.vec3({0, 0, 0, 2, 0, 0});
  const int rot = g.accessor(std::vector<float>{0, 0, 0, 1, 0, 0, float(h), float(h)}, kFloat, "VEC4", 4);
  const int step = g.vec3({1, 1, 1, 3, 3, 3});
  // CUBICSPLINE keys: in-tangent, value, out-tangent each.
  const int cubic = g.vec3({0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0});
  g.add("nodes", {{"mesh", 0}, {"children", {1}}});
  g.add("nodes", {{"mesh", 0}, {"translation", {1, 0, 0}}});
  g.add("nodes", {{"mesh", 0}});
  g.scene({0, 2});
  json samplers = json::array({{{"input", t01}, {"output", lin}, {"interpolation", "LINEAR"}},
                               {{"input", t01}, {"output", rot}},
                               {{"input", t01}, {"output", step}, {"interpolation", "STEP"}},
                               {{"input", t02}, {"output", cubic}, {"interpolation", "CUBICSPLINE"}},
                               {{"input", t01}, {"output", g.scalars({0, 1})}}});
  json channels = json::array({{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}},
                               {{"sampler", 1}, {"target", {{"node", 0}, {"path", "rotation"}}}},
                               {{"sampler", 2}, {"target", {{"node", 1}, {"path", "scale"}}}},
                               {{"sampler", 3}, {"target", {{"node", 2}, {"path", "translation"}}}},
                               {{"sampler", 4}, {"target", {{"node", 2}, {"path", "weights"}}}}});  // ignored
  g.add("animations", {{"name", "move"}, {"samplers", samplers}, {"channels", channels}});
  g.add("animations", {{"name", "still"}, {"samplers", json::array({{{"input", t01}, {"output", lin}}})},
                       {"channels", json::array({{{"sampler", 0}, {"target", {{"node", 2}, {"path", "translation"}}}}})}});
  g.write_gltf(dir + "/m.gltf");
  const Scene s = scene_of(dir, "m.gltf", R"(, "fps": 10)");
  const MeshObject& o = s.world->meshes[0];
  EXPECT_TRUE(o.moves());
  // The weights channel is left out, and said so.
  EXPECT_EQ(s.world->notes, (std::vector<std::string>{"m.gltf: morph targets are not drawn (0 primitives with targets, 1 weights "
                                                      "channels ignored): meshes keep their base shape"}));
  ASSERT_EQ(o.primitives.size(), 3u);
  const double fps = s.world->fps;
  // Frame 5 at 10 fps = 0.5 s: node 0 at (1, 0, 0) turned 45 degrees about z (slerp).
  const double c = std::cos(std::numbers::pi / 4);
  expect_point(apply(o.model_at(0, 5, fps), 1, 0, 0), {1 + c, c, 0}, "LINEAR translation + slerp", 1e-6);
  // Node 1 under node 0: STEP keeps scale 1 until 1 s; its (1, 0, 0) offset turned too.
  expect_point(apply(o.model_at(1, 5, fps), 1, 0, 0), {1 + 2 * c, 2 * c, 0}, "STEP before its key", 1e-6);
  // At 1 s and beyond (clamped): translation 2, rotation 90, scale 3.
  expect_point(apply(o.model_at(1, 10, fps), 1, 0, 0), {2, 1 + 3, 0}, "STEP at its key", 1e-6);
  expect_point(apply(o.model_at(1, 30, fps), 1, 0, 0), {2, 4, 0}, "clamped after the last key", 1e-6);
  expect_point(apply(o.model_at(0, -10, fps), 1, 0, 0), {1, 0, 0}, "clamped before the first key", 1e-6);
  // CUBICSPLINE at 1 s of [0, 2]: s = 1/2, dt = 2: (s^3 - 2s^2 + s) dt b0 + (-2s^3 + 3s^2) v1 = 0.25 + 0.5.
  expect_point(apply(o.model_at(2, 10, fps), 0, 0, 0), {0.75, 0, 0}, "CUBICSPLINE Hermite", 1e-6);
  // At 0.5 s: s = 1/4: (1/64 - 1/8 + 1/4) * 2 + (-2/64 + 3/16) = 0.28125 + 0.15625.
  expect_point(apply(o.model_at(2, 5, fps), 0, 0, 0), {0.4375, 0, 0}, "CUBICSPLINE at a quarter", 1e-6);
  // "animation" picks another by name or index, or none.
  const Scene still = scene_of(dir, "m.gltf", R"(, "fps": 10)", R"(, "animation": "still")");
  expect_point(apply(still.world->meshes[0].model_at(0, 5, 10), 1, 0, 0), {1, 0, 0}, "node 0 not animated", 1e-6);
  expect_point(apply(still.world->meshes[0].model_at(2, 5, 10), 0, 0, 0), {1, 0, 0}, "still's LINEAR", 1e-6);
  const Scene none = scene_of(dir, "m.gltf", "", R"(, "animation": false)");
  EXPECT_FALSE(none.world->meshes[0].moves());
  EXPECT_TRUE(scene_of(dir, "m.gltf", "", R"(, "animation": 1)").world->meshes[0].moves());
}

// The header of a PNG of width x height (no pixels to speak of): enough for
// a reader to learn its size, which is all the texture bound needs.
std::string png_header(std::uint32_t width, std::uint32_t height) {
  auto crc32 = [](const std::string& bytes) {
    std::uint32_t c = 0xFFFFFFFFu;
    for (unsigned char b : bytes) {
      c ^= b;
      for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
    }
    return c ^ 0xFFFFFFFFu;
  };
  auto be32 = [](std::uint32_t v) {
    return std::string{char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
  };
  auto chunk = [&](const std::string& type, const std::string& data) {
    return be32(std::uint32_t(data.size())) + type + data + be32(crc32(type + data));
  };
  const std::string ihdr = be32(width) + be32(height) + std::string{8, 2, 0, 0, 0};
  return std::string("\x89PNG\r\n\x1a\n", 8) + chunk("IHDR", ihdr) + chunk("IDAT", std::string("\x78\x9c\x03\x00", 4)) +
         chunk("IEND", "");
}

// The bound of 2^24 triangles is summed over a glTF's nodes and the scene's
// objects: one mesh of 4096 triangles under 4096 nodes is the whole bound
// (loaded), and one triangle more, in the same file or an OBJ after it, is
// refused naming the file.
TEST(Gltf, TriangleBoundIsSummedOverNodesAndObjects) {
  const std::string dir = testing::temp_dir("gltf_bound");
  auto write = [&](int nodes) {
    Gltf g;
    g.triangle_mesh(kTriangle, std::vector<std::uint8_t>(3 * 4096, 0), kUByte);  // degenerate, but triangles
    std::vector<int> roots;
    for (int i = 0; i < nodes; ++i) {
      g.add("nodes", {{"mesh", 0}});
      roots.push_back(i);
    }
    g.scene(roots);
    g.write_gltf(dir + "/m" + std::to_string(nodes) + ".gltf");
  };
  write(4096);
  write(4097);
  write(1);
  std::ofstream(dir + "/one.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\n# a face\nf 1 2 3\n";
  auto error = [&](const std::string& objects) {
    std::ofstream(dir + "/s.json") << R"({"width": 8, "height": 8, "camera": {}, "objects": [)" << objects << "]}";
    try {
      load_scene(dir + "/s.json");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  std::ofstream(dir + "/s.json") << R"({"width": 8, "height": 8, "camera": {}, "objects": [{"type": "mesh", "path": "m4096.gltf"}]})";
  const Scene full = load_scene(dir + "/s.json");
  EXPECT_EQ(full.world->triangles(), std::int64_t(1) << 24);
  EXPECT_EQ(full.world->meshes[0].primitives.size(), 4096u);
  EXPECT_EQ(full.world->meshes[0].primitives[0].data, full.world->meshes[0].primitives[4095].data);  // shared
  const std::string gltf = R"({"type": "mesh", "path": "m4096.gltf"})";
  EXPECT_NE(error(R"({"type": "mesh", "path": "m4097.gltf"})")
                .find("objects[0].path: m4097.gltf: more than 16777216 triangles (the bound of a scene)"),
            std::string::npos) << error(R"({"type": "mesh", "path": "m4097.gltf"})");
  const std::string obj = error(gltf + R"(, {"type": "mesh", "path": "one.obj"})");
  EXPECT_NE(obj.find("objects[1].path: one.obj: line 5: more than the 0 triangles left of the bound of a scene "
                     "(16777216 in all, over its meshes)"), std::string::npos) << obj;
  const std::string second = error(gltf + R"(, {"type": "mesh", "path": "m1.gltf"})");
  EXPECT_NE(second.find("objects[1].path: m1.gltf: more than the 0 triangles left of the bound"), std::string::npos) << second;
  const std::string inline_mesh = error(gltf + R"(, {"type": "mesh", "positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]]})");
  EXPECT_NE(inline_mesh.find("objects[1].positions: beyond the bound of 16777216 triangles in a scene"), std::string::npos)
      << inline_mesh;
}

// One broken element per case, each in a file of its own.
TEST(Gltf, RefusesBadFilesNamingTheElement) {
  const std::string dir = testing::temp_dir("gltf_bad");
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  auto base = [] {
    Gltf g;
    g.triangle_mesh(kTriangle, std::vector<std::uint16_t>{0, 1, 2}, kUShort);
    g.add("nodes", {{"mesh", 0}});
    g.scene({0});
    return g;
  };
  struct Case {
    const char* what;
    std::function<void(Gltf&)> edit;
    std::string expect;
  };
  const std::vector<Case> cases = {
      {"index out of range", [](Gltf& g) { g.doc["meshes"][0]["primitives"][0]["indices"] = g.accessor(std::vector<std::uint16_t>{0, 1, 5}, kUShort, "SCALAR", 1); },
       "m.gltf: meshes[0].primitives[0].indices: index 5 (element 2) out of range (3 vertices)"},
      {"NaN position", [&](Gltf& g) { g.doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = g.vec3({0, 0, 0, nan, 0, 0, 0, 1, 0}); },
       "m.gltf: accessors[2]: element 1 is not finite (NaN)"},
      {"Inf normal", [&](Gltf& g) { g.doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = g.vec3({0, 0, 1, 0, 0, 1, 0, inf, 1}); },
       "m.gltf: accessors[2]: element 2 is not finite (Inf)"},
      {"normals count", [](Gltf& g) { g.doc["meshes"][0]["primitives"][0]["attributes"]["NORMAL"] = g.vec3({0, 0, 1}); },
       "m.gltf: meshes[0].primitives[0].attributes.NORMAL: 1 elements for 3 positions"},
      {"accessor past its view", [](Gltf& g) { g.doc["accessors"][0]["count"] = 100; },
       "m.gltf: accessors[0]: 100 elements from byte 0 run past its bufferView's 36 bytes"},
      {"position of 2 numbers", [](Gltf& g) { g.doc["accessors"][0]["type"] = "VEC2"; },
       "m.gltf: accessors[0]: an accessor of the wrong type for meshes[0].primitives[0].attributes.POSITION (VEC2)"},
      {"colours not normalized", [](Gltf& g) { g.doc["meshes"][0]["primitives"][0]["attributes"]["COLOR_0"] = g.accessor(std::vector<std::uint8_t>{255, 0, 0, 0, 255, 0, 0, 0, 255}, kUByte, "VEC3", 3); },
       "m.gltf: meshes[0].primitives[0].attributes.COLOR_0: componentType 5121 not normalized (expected FLOAT, or normalized UNSIGNED_BYTE or UNSIGNED_SHORT)"},
      {"sparse", [](Gltf& g) { g.doc["accessors"][0]["sparse"] = {{"count", 1}, {"indices", {{"bufferView", 1}, {"componentType", kUShort}}}, {"values", {{"bufferView", 0}}}}; },
       "m.gltf: accessors[0]: sparse accessors are not supported"},
      {"float indices", [](Gltf& g) { g.doc["meshes"][0]["primitives"][0]["indices"] = g.scalars({0, 1, 2}); },
       "m.gltf: meshes[0].primitives[0].indices: indices of componentType 5126 (expected an unsigned integer type)"},
      {"lines", [](Gltf& g) { g.doc["meshes"][0]["primitives"][0]["mode"] = 1; },
       "m.gltf: meshes[0].primitives[0].mode: mode 1 (points or lines): accumcl draws triangles only"},
      {"node matrix overflow", [](Gltf& g) { g.doc["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 12345.5, 0, 0, 1}; g.raw = {"12345.5", "1e400"}; },
       // JSON holds no Inf: tinygltf's parser refuses the number (binary data is checked: NaN, Inf below).
       "m.gltf: number overflow parsing '1e400'"},
      {"zero quaternion", [](Gltf& g) { g.doc["nodes"][0]["rotation"] = {0, 0, 0, 0}; }, "m.gltf: nodes[0].rotation: a zero quaternion is no rotation"},
      {"child out of range", [](Gltf& g) { g.doc["nodes"][0]["children"] = {7}; }, "m.gltf: nodes[0].children: child node 7 out of range (1)"},
      {"two parents", [](Gltf& g) { g.add("nodes", {{"children", {0}}}); g.add("nodes", {{"children", {0}}}); },
       "m.gltf: nodes[0]: a child of nodes[1] and of nodes[2] (a node has one parent)"},
      {"cycle", [](Gltf& g) { g.doc["nodes"][0]["children"] = {1}; g.add("nodes", {{"children", {0}}}); }, "m.gltf: nodes[0]: its parents form a cycle"},
      {"mesh out of range", [](Gltf& g) { g.doc["nodes"][0]["mesh"] = 4; }, "m.gltf: nodes[0].mesh: mesh 4 out of range (1)"},
      {"required extension", [](Gltf& g) { g.doc["extensionsRequired"] = {"KHR_draco_mesh_compression"}; g.doc["extensionsUsed"] = {"KHR_draco_mesh_compression"}; },
       "m.gltf: extensionsRequired: KHR_draco_mesh_compression is not supported"},
      {"mirrored repeat", [](Gltf& g) {
         g.add("images", {{"uri", "tex.png"}});
         g.add("samplers", {{"wrapS", 33648}});
         g.add("textures", {{"source", 0}, {"sampler", 0}});
         g.add("materials", {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
         g.doc["meshes"][0]["primitives"][0]["material"] = 0;
       }, "m.gltf: samplers[0].wrapS: MIRRORED_REPEAT is not supported (REPEAT or CLAMP_TO_EDGE)"},
      {"texture without uvs", [](Gltf& g) {
         g.add("images", {{"uri", "tex.png"}});
         g.add("textures", {{"source", 0}});
         g.add("materials", {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
         g.doc["meshes"][0]["primitives"][0]["material"] = 0;
       }, "m.gltf: meshes[0].primitives[0]: a base colour texture without TEXCOORD_0"},
      {"missing image", [](Gltf& g) {
         g.add("images", {{"uri", "gone.png"}});
         g.add("textures", {{"source", 0}});
         g.add("materials", {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
         g.doc["meshes"][0]["primitives"][0]["material"] = 0;
       }, "m.gltf: images[0]: cannot read its image \"gone.png\""},
      {"undecodable image", [](Gltf& g) { g.add("images", {{"uri", "data:image/png;base64," + base64({0x89, 'P', 'N', 'G', 1, 2, 3})}}); }, "m.gltf: "},
      {"texture beyond its bound", [](Gltf& g) {
         const std::string png = png_header(16384, 8192);
         g.add("images", {{"uri", "data:image/png;base64," + base64(std::vector<std::uint8_t>(png.begin(), png.end()))}});
       }, "m.gltf: images[0]: 16384x8192 texels is beyond the bound of 67108864 for a texture"},
      {"beyond the triangle bound", [](Gltf& g) { g.add("accessors", {{"bufferView", 1}, {"componentType", kUInt}, {"count", 3 * (std::int64_t(1) << 24) + 3}, {"type", "SCALAR"}});
                                                  g.doc["meshes"][0]["primitives"][0]["indices"] = 2; },
       "m.gltf: more than 16777216 triangles (the bound of a scene)"},
      {"times not increasing", [](Gltf& g) {
         const int t = g.scalars({0, 1, 1});
         const int v = g.vec3({0, 0, 0, 1, 0, 0, 2, 0, 0});
         g.add("animations", {{"samplers", json::array({{{"input", t}, {"output", v}}})},
                              {"channels", json::array({{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}}})}});
       }, "m.gltf: animations[0].samplers[0].input: key times not increasing at key 2"},
      {"cubic spline values", [](Gltf& g) {
         const int t = g.scalars({0, 1});
         const int v = g.vec3({0, 0, 0, 1, 0, 0});
         g.add("animations", {{"samplers", json::array({{{"input", t}, {"output", v}, {"interpolation", "CUBICSPLINE"}}})},
                              {"channels", json::array({{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}}})}});
       }, "m.gltf: animations[0].samplers[0].output: 2 values for 2 keys (expected 6)"},
      {"zero quaternion key", [](Gltf& g) {
         const int t = g.scalars({0, 1});
         const int v = g.accessor(std::vector<float>{0, 0, 0, 1, 0, 0, 0, 0}, kFloat, "VEC4", 4);
         g.add("animations", {{"samplers", json::array({{{"input", t}, {"output", v}}})},
                              {"channels", json::array({{{"sampler", 0}, {"target", {{"node", 0}, {"path", "rotation"}}}}})}});
       }, "m.gltf: animations[0].samplers[0].output: key 1: a zero quaternion is no rotation"},
      {"NaN key", [&](Gltf& g) {
         const int t = g.scalars({0, nan});
         const int v = g.vec3({0, 0, 0, 1, 0, 0});
         g.add("animations", {{"samplers", json::array({{{"input", t}, {"output", v}}})},
                              {"channels", json::array({{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}}})}});
       }, "m.gltf: accessors[2]: element 1 is not finite (NaN)"},
  };
  Image tex(1, 1, 3, 0.5f);
  write_image(dir + "/tex.png", tex);
  for (const Case& c : cases) {
    Gltf g = base();
    c.edit(g);
    g.write_gltf(dir + "/m.gltf");
    std::string e = "(no error)";
    try {
      scene_of(dir, "m.gltf");
    } catch (const InputError& err) {
      e = err.what();
    }
    EXPECT_NE(e.find("objects[0].path: " + c.expect), std::string::npos) << c.what << ": got " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << c.what << ": one line: " << e;
  }
  // Files that are no glTF at all, and one that is not there.
  struct File {
    const char* name;
    std::string bytes;
    const char* expect;
  } files[] = {{"broken.gltf", "{\"asset\": ", "broken.gltf: "},
               {"random.glb", "glTF\2\0\0\0garbage", "random.glb: "},
               {"empty.gltf", "", "empty.gltf: "},
               {"gone.gltf", "", "gone.gltf: no such file"}};
  for (const File& f : files) {
    if (std::string(f.name) != "gone.gltf") std::ofstream(dir + "/" + f.name, std::ios::binary) << f.bytes;
    std::string e = "(no error)";
    try {
      scene_of(dir, f.name);
    } catch (const InputError& err) {
      e = err.what();
    }
    EXPECT_NE(e.find(std::string("objects[0].path: ") + f.expect), std::string::npos) << f.name << ": got " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << f.name << ": one line: " << e;
  }
  const testing::CliResult r = testing::run_cli("render '" + dir + "/s.json' --out '" + dir + "/o.png' --quiet");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("gone.gltf: no such file"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace accumcl
