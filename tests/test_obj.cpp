// Wavefront OBJ meshes in 3D scenes: positions, normals (or none), texture
// coordinates (v -> 1 - v), triangulated faces, one primitive per material
// with its .mtl's Ka/Kd/Ks/Ns/Ke and map_Kd; and every bad file refused with
// one line naming the file and the line.
#include "accumcl/error.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/scene.hpp"
#include "cli_runner.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <algorithm>
#include <string>

namespace accumcl {
namespace {

// A scene of one mesh object from `obj` (written to DIR/m.obj), with `lights`.
Scene load_obj_scene(const std::string& dir, const std::string& obj, bool lights = false,
                     const std::string& extra = "") {
  std::ofstream(dir + "/m.obj") << obj;
  std::ofstream(dir + "/s.json") << R"({"width": 16, "height": 16, "camera": {})"
                                 << (lights ? R"(, "lights": [{}])" : "")
                                 << R"(, "objects": [{"type": "mesh", "path": "m.obj")" << extra << "}]}";
  return load_scene(dir + "/s.json");
}

std::string error_of(const std::string& dir, const std::string& obj) {
  try {
    load_obj_scene(dir, obj);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

using V3 = std::array<float, 3>;
using Tri = std::array<std::uint32_t, 3>;

TEST(Obj, ReadsPositionsNormalsUvsAndMaterials) {
  const std::string dir = testing::temp_dir("obj_materials");
  // A 2 x 2 texture: texels k / 255 of their 8-bit values, row 0 the top.
  Image tex(2, 2, 3);
  tex.at(0, 0, 0) = 1.0f;
  tex.at(1, 1, 1) = 1.0f;
  write_image(dir + "/tex.png", tex);
  std::ofstream(dir + "/m.mtl") << "newmtl red\nKa 0.1 0.2 0.3\nKd 0.9 0.1 0.1\nKs 0.5 0.5 0.5\nNs 40\nKe 0 0 0.25\n"
                                   "newmtl shiny\nKd 1 1 1\nNs 900\nmap_Kd -clamp on tex.png\n";
  const std::string obj =
      "# a quad in two materials\nmtllib m.mtl\n"
      "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\n"
      "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 0.25\n"
      "vn 0 0 1\nvn 0 1 0\n"
      "usemtl red\nf 1/1/1 2/2/1 3/3/1 4/4/1\n"   // a quad: two triangles sharing an edge
      "usemtl shiny\nf -4/1/2 5/2/2 -3/3/2\n"      // negative indices count back from the last
      "usemtl red\nf 2/2/1 5/2/1 3/3/1\n";         // back to the first material
  const Scene s = load_obj_scene(dir, obj, true);
  const MeshObject& m = s.world->meshes[0];
  EXPECT_EQ(m.name, "m.obj");
  // The files read, for caches keyed by the scene's text: the OBJ, its .mtl, the texture once.
  EXPECT_EQ(s.world->files, (std::vector<std::string>{dir + "/m.obj", dir + "/m.mtl", dir + "/tex.png"}));
  ASSERT_EQ(m.primitives.size(), 2u);  // one per material, in the order first used
  const Primitive& red = m.primitives[0];
  const MeshData& d = *red.data;
  ASSERT_EQ(d.triangles.size(), 3u);
  // The quad's corners 1, 2, 3, 4 and the last face's 5, shared where (v, vt, vn)
  // repeats; their order is the triangulation's.
  ASSERT_EQ(d.positions.size(), 5u);
  auto at = [&](const V3& p) {
    const auto it = std::find(d.positions.begin(), d.positions.end(), p);
    EXPECT_NE(it, d.positions.end()) << p[0] << " " << p[1] << " " << p[2];
    return std::uint32_t(it - d.positions.begin());
  };
  const std::uint32_t v1 = at({0, 0, 0}), v2 = at({1, 0, 0}), v3 = at({1, 1, 0}), v4 = at({0, 1, 0}), v5 = at({2, 0, 0});
  // Both triangles keep the quad's counter-clockwise order and cover it.
  std::set<std::uint32_t> quad;
  double area = 0;
  for (int t = 0; t < 2; ++t) {
    const Tri& tri = d.triangles[t];
    for (std::uint32_t i : tri) quad.insert(i);
    const V3 &a = d.positions[tri[0]], &b = d.positions[tri[1]], &c = d.positions[tri[2]];
    const double z = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
    EXPECT_GT(z, 0) << "triangle " << t << " counter-clockwise";
    area += z / 2;
  }
  EXPECT_EQ(quad, (std::set<std::uint32_t>{v1, v2, v3, v4}));
  EXPECT_DOUBLE_EQ(area, 1.0);
  EXPECT_EQ(d.triangles[2], (Tri{v2, v5, v3}));  // (2/2/1) and (3/3/1) reused
  ASSERT_EQ(d.normals.size(), 5u);
  EXPECT_EQ(d.normals[v1], (V3{0, 0, 1}));
  ASSERT_EQ(d.uvs.size(), 5u);
  EXPECT_EQ(d.uvs[v3], (std::array<float, 2>{1, 0}));     // vt 1 1: v -> 1 - v
  EXPECT_EQ(d.uvs[v4], (std::array<float, 2>{0, 0.75f}));  // vt 0 0.25
  EXPECT_EQ(d.uvs[v1], (std::array<float, 2>{0, 1}));
  EXPECT_TRUE(red.lit);
  EXPECT_NEAR(red.material.ambient[0], 0.1, 1e-7);  // .mtl values are float in tinyobjloader
  EXPECT_NEAR(red.material.ambient[1], 0.2, 1e-7);  // .mtl values are float in tinyobjloader
  EXPECT_NEAR(red.material.ambient[2], 0.3, 1e-7);  // .mtl values are float in tinyobjloader
  EXPECT_NEAR(red.material.diffuse[0], 0.9, 1e-7);  // .mtl values are float in tinyobjloader
  EXPECT_NEAR(red.material.diffuse[1], 0.1, 1e-7);  // .mtl values are float in tinyobjloader
  EXPECT_NEAR(red.material.diffuse[2], 0.1, 1e-7);  // .mtl values are float in tinyobjloader
  EXPECT_NEAR(red.material.specular[0], 0.5, 1e-7);  // .mtl values are float in tinyobjloader
  EXPECT_NEAR(red.material.specular[1], 0.5, 1e-7);  // .mtl values are float in tinyobjloader
  EXPECT_NEAR(red.material.specular[2], 0.5, 1e-7);  // .mtl values are float in tinyobjloader
  EXPECT_NEAR(red.material.emission[0], 0, 1e-7);  // .mtl values are float in tinyobjloader
  EXPECT_NEAR(red.material.emission[1], 0, 1e-7);  // .mtl values are float in tinyobjloader
  EXPECT_NEAR(red.material.emission[2], 0.25, 1e-7);  // .mtl values are float in tinyobjloader
  EXPECT_EQ(red.material.shininess, 40);
  EXPECT_FLOAT_EQ(red.color[0], 0.9f);  // unlit: Kd
  EXPECT_FALSE(red.texture);

  const Primitive& shiny = m.primitives[1];
  ASSERT_EQ(shiny.data->triangles.size(), 1u);
  EXPECT_EQ(shiny.data->positions[0], (V3{1, 0, 0}));  // -4 of 5 vertices: the second
  EXPECT_EQ(shiny.data->positions[2], (V3{1, 1, 0}));  // -3 of 5: the third
  EXPECT_EQ(shiny.data->normals[0], (V3{0, 1, 0}));
  EXPECT_EQ(shiny.material.shininess, 128);  // Ns 900: glMaterial's largest
  EXPECT_EQ(s.world->notes, (std::vector<std::string>{"m.obj: material shiny: Ns 900 clamped to 128 (glMaterial's range)"}));
  ASSERT_TRUE(shiny.texture);
  EXPECT_EQ(shiny.texture->width, 2);
  EXPECT_EQ(shiny.texture->wrap_s, Wrap::Clamp);  // -clamp on
  EXPECT_EQ(shiny.texture->texels[0], (std::array<float, 4>{1, 0, 0, 1}));
  EXPECT_EQ(shiny.texture->texels[3], (std::array<float, 4>{0, 1, 0, 1}));
  EXPECT_EQ(shiny.texture->texels[1], (std::array<float, 4>{0, 0, 0, 1}));

  // The scene's material and colour win over the .mtl's; "lit": false over the lights.
  const Scene o = load_obj_scene(dir, obj, true,
                                 R"(, "lit": false, "color": [0, 1, 0], "material": {"diffuse": [0.5, 0.5, 0.5]})");
  for (const Primitive& p : o.world->meshes[0].primitives) {
    EXPECT_FALSE(p.lit);
    EXPECT_EQ(p.color, (std::array<float, 4>{0, 1, 0, 1}));
    EXPECT_EQ(p.material.diffuse, (Vec3{0.5, 0.5, 0.5}));
    EXPECT_DOUBLE_EQ(p.material.ambient[0], 0.2);  // the rest GL's defaults
  }
}

TEST(Obj, WithoutNormalsOrMaterial) {
  const std::string dir = testing::temp_dir("obj_plain");
  const Scene s = load_obj_scene(dir, "v 0 0 -1\nv 1 0 -1\nv 0 1 -1\nv 1 1 -1 \r\nf 1 2 3\nf 3 2 4\n", true);
  const Primitive& p = s.world->meshes[0].primitives[0];
  EXPECT_TRUE(p.data->normals.empty());  // the vertex stage takes the face's
  EXPECT_TRUE(p.data->uvs.empty());
  EXPECT_TRUE(p.data->colors.empty());
  EXPECT_EQ(p.data->triangles, (std::vector<Tri>{{0, 1, 2}, {2, 1, 3}}));
  EXPECT_EQ(p.data->positions[3], (V3{1, 1, -1}));
  EXPECT_TRUE(p.lit);
  EXPECT_DOUBLE_EQ(p.material.diffuse[0], 0.8);  // GL's default material
  // Vertex colours (x y z r g b) where every vertex has them.
  const Scene c = load_obj_scene(dir, "v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nf 1 2 3\n");
  ASSERT_EQ(c.world->meshes[0].primitives[0].data->colors.size(), 3u);
  EXPECT_EQ(c.world->meshes[0].primitives[0].data->colors[1], (std::array<float, 4>{0, 1, 0, 1}));
}

TEST(Obj, RefusesBadFilesNamingTheLine) {
  const std::string dir = testing::temp_dir("obj_bad");
  std::ofstream(dir + "/ok.mtl") << "newmtl a\nKd 1 1 1\nmap_Kd missing.png\nnewmtl b\nmap_Kd garbage.png\n";
  std::ofstream(dir + "/garbage.png") << "\x89PNG but not really";
  const std::string quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";
  struct Case {
    const char* what;
    std::string obj;
    std::string expect;
  } cases[] = {
      {"index out of range", quad + "f 1 2 3\nf 1 3 5\n", "s.json: objects[0].path: m.obj: line 6: index 5 out of range (4 vertices)"},
      // OBJ indices name vertices defined before the face.
      {"index ahead of its vertex", "v 0 0 0\nv 1 0 0\nf 1 2 3\nv 0 1 0\n", "m.obj: line 3: index 3 out of range (2 vertices)"},
      {"negative index too far back", quad + "f -1 -2 -5\n", "m.obj: line 5: index -5 out of range (4 vertices)"},
      {"index 0", quad + "f 0 1 2\n", "m.obj: line 5: index 0 out of range (4 vertices; OBJ counts from 1)"},
      {"normal index", quad + "vn 0 0 1\nf 1//1 2//1 3//2\n", "m.obj: line 6: normal index 2 out of range (1 normals)"},
      {"uv index", quad + "vt 0 0\nf 1/2 2/1 3/1\n", "m.obj: line 6: texture coordinate index 2 out of range (1 texture coordinates)"},
      {"NaN vertex", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", "m.obj: line 2: vertex: nan is not a finite number"},
      {"Inf vertex", "v 0 0 0\nv 1e39 0 0\nv 0 1 0\nf 1 2 3\n", "m.obj: line 2: vertex: 1e39 is not a finite number (of float range)"},
      {"NaN normal", quad + "vn 0 NaN 1\nf 1//1 2//1 3//1\n", "m.obj: line 5: normal: NaN is not a finite number"},
      {"malformed number", "v 0 0 0\nv 1 0x 0\n", "m.obj: line 2: vertex: '0x' is not a number"},
      {"short vertex", "v 0 0\n", "m.obj: line 1: vertex: 2 numbers (expected 3 to 7)"},
      {"face of two", quad + "f 1 2\n", "m.obj: line 5: a face of 2 vertices (at least 3)"},
      {"malformed index", quad + "f 1 2 x\n", "m.obj: line 5: index 'x' is not an integer"},
      {"mixed normals", quad + "vn 0 0 1\nf 1//1 2//1 3//1\nf 1 3 4\n",
       "m.obj: line 7: a face corner without normals, where line 6's has them (give every face corner normals or none)"},
      {"no faces", quad, "m.obj: no faces"},
      {"missing mtl", "mtllib nope.mtl\n" + quad + "f 1 2 3\n", "m.obj: line 1: mtllib nope.mtl: no such file"},
      {"unknown material", "mtllib ok.mtl\n" + quad + "usemtl c\nf 1 2 3\n", "m.obj: usemtl c: no such material in its .mtl files"},
      {"missing texture", "mtllib ok.mtl\n" + quad + "vt 0 0\nusemtl a\nf 1/1 2/1 3/1\n", "m.obj: map_Kd missing.png: texture: "},
      {"unreadable texture", "mtllib ok.mtl\n" + quad + "vt 0 0\nusemtl b\nf 1/1 2/1 3/1\n", "m.obj: map_Kd garbage.png: texture: "},
      {"texture without uvs", "mtllib ok.mtl\n" + quad + "usemtl a\nf 1 2 3\n", "m.obj: material a: map_Kd missing.png on faces without texture coordinates"},
      {"binary", std::string("v 0 0 0\0\1\2", 10), "m.obj: not a Wavefront OBJ file (it holds NUL bytes)"},
  };
  for (const Case& c : cases) {
    const std::string e = error_of(dir, c.obj);
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.what << ": got " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << c.what << ": one line: " << e;
  }
  // The loader's notes reach the command's stderr, before the render.
  std::ofstream(dir + "/n.mtl") << "newmtl shiny\nKd 1 1 1\nNs 900\n";
  std::ofstream(dir + "/m.obj") << "mtllib n.mtl\nv 0 0 -2\nv 1 0 -2\nv 0 1 -2\nusemtl shiny\nf 1 2 3\n";
  std::ofstream(dir + "/s.json") << R"({"width": 8, "height": 8, "camera": {}, "objects": [{"type": "mesh", "path": "m.obj"}]})";
  const testing::CliResult noted = testing::run_cli("render '" + dir + "/s.json' --out '" + dir + "/n.png' --quiet");
  EXPECT_EQ(noted.status, 0) << noted.err;
  EXPECT_NE(noted.err.find("accumcl: note: m.obj: material shiny: Ns 900 clamped to 128 (glMaterial's range)"),
            std::string::npos) << noted.err;
  std::filesystem::remove(dir + "/m.obj");
  std::ofstream(dir + "/s.json") << R"({"width": 16, "height": 16, "camera": {}, "objects": [{"type": "mesh", "path": "m.obj"}]})";
  const testing::CliResult r = testing::run_cli("render '" + dir + "/s.json' --out '" + dir + "/o.png' --quiet");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("objects[0].path: m.obj: no such file"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace accumcl
