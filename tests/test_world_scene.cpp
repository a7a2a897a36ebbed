// 3D scenes' keys (a scene with a `camera` key): every key into the World,
// the defaults of world.hpp, the lighting decision, and each bad-input class
// refused with one line naming the JSON path (and, through the command,
// exit status 2 before any device work).
#include "accumcl/error.hpp"
#include "accumcl/image_io.hpp"
#include "accumcl/scene.hpp"
#include "cli_runner.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace accumcl {
namespace {

std::string error_of(const std::string& json, const std::string& dir = ".") {
  try {
    parse_scene(json, dir, "s.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// A 3D scene around `camera`, `rest` (more root keys, with a leading comma)
// and one inline triangle with `mesh` (more keys of it, leading comma).
std::string scene3d(const std::string& camera, const std::string& rest = "", const std::string& mesh = "") {
  return R"({"width": 64, "height": 48, "camera": )" + camera + rest +
         R"(, "objects": [{"type": "mesh", "positions": [[0, 0, -3], [1, 0, -3], [0, 1, -3]], "indices": [[0, 1, 2]])" +
         mesh + "}]}";
}

TEST(WorldScene, ParsesEveryKey) {
  const std::string json = R"({
    "width": 400, "height": 300, "frames": [0, 23], "background": [0, 0, 0], "fps": 30,
    "camera": {"type": "perspective", "yfov": 45, "near": 1, "far": 15,
               "position": [0, 0, 0], "target": [0, 0, -5], "up": [0, 1, 0],
               "aperture": 0.33, "focus": 5,
               "motion": {"velocity": [0.1, 0, 0], "acceleration": [0.01, 0, 0]}},
    "light_model": {"ambient": [0.1, 0.2, 0.3], "local_viewer": true, "two_side": true},
    "lights": [{"position": [0, 3, 3, 0], "ambient": [0.5, 0, 0], "diffuse": [1, 0.5, 1], "specular": [1, 1, 0.25]},
               {"position": [1, 2, 3, 1], "spot_direction": [0, -1, 0], "spot_exponent": 10, "spot_cutoff": 30,
                "constant_attenuation": 0.5, "linear_attenuation": 0.25, "quadratic_attenuation": 0.125}],
    "objects": [
      {"type": "mesh", "positions": [[0, 0, -3], [1, 0, -3], [0, 1, -3], [1, 1, -3]],
       "indices": [[0, 1, 2], [2, 1, 3]], "normals": [[0, 0, 1], [0, 0, 1], [0, 0, 1], [0, 0, 1]],
       "colors": [[1, 0, 0], [0, 1, 0, 0.5], [0, 0, 1], [1, 1, 1]], "uvs": [[0, 0], [1, 0], [0, 1], [1, 1]],
       "translation": [-1.1, -0.5, -4.5], "rotation": [0, 1, 0, 30], "scale": [1, 2, 3],
       "front_face": "cw", "cull": "front_and_back", "shading": "flat",
       "material": {"ambient": [0.1745, 0.01175, 0.01175], "diffuse": [0.61424, 0.04136, 0.04136],
                    "specular": [0.727811, 0.626959, 0.626959], "shininess": 76.8, "emission": [0, 0.5, 0]},
       "motion": {"velocity": [1, 2, 3], "acceleration": [4, 5, 6], "angular_velocity": 0.05, "axis": [1, 0, 0]}},
      {"type": "mesh", "positions": [[0, 0, -3], [1, 0, -3], [0, 1, -3]], "color": [1, 0, 0], "lit": false,
       "cull": "back", "front_face": "ccw", "shading": "smooth"}]})";
  const Scene s = parse_scene(json);
  ASSERT_TRUE(s.is_3d());
  EXPECT_TRUE(s.objects.empty());
  EXPECT_EQ(s.channels, 3);
  EXPECT_EQ(s.width, 400);
  EXPECT_EQ(s.last_frame, 23);
  const World& w = *s.world;
  EXPECT_EQ(w.fps, 30);
  const Camera& c = w.camera;
  EXPECT_EQ(c.type, Projection::Perspective);
  EXPECT_EQ(c.yfov, 45);
  EXPECT_EQ(c.near, 1);
  EXPECT_EQ(c.far, 15);
  EXPECT_EQ(c.target, (Vec3{0, 0, -5}));
  EXPECT_EQ(c.aperture, 0.33);
  EXPECT_EQ(c.focus, 5);
  EXPECT_EQ(c.motion.velocity, (Vec3{0.1, 0, 0}));
  EXPECT_EQ(c.motion.acceleration, (Vec3{0.01, 0, 0}));
  EXPECT_FALSE(c.camera_to_world);
  EXPECT_FLOAT_EQ(w.light_model.ambient[2], 0.3f);
  EXPECT_TRUE(w.light_model.local_viewer);
  EXPECT_TRUE(w.light_model.two_side);
  ASSERT_EQ(w.lights.size(), 2u);
  EXPECT_EQ(w.lights[0].position, (Vec4{0, 3, 3, 0}));
  EXPECT_FLOAT_EQ(w.lights[0].ambient[0], 0.5f);
  EXPECT_FLOAT_EQ(w.lights[0].diffuse[1], 0.5f);
  EXPECT_FLOAT_EQ(w.lights[0].specular[2], 0.25f);
  EXPECT_EQ(w.lights[1].spot_direction, (Vec3{0, -1, 0}));
  EXPECT_EQ(w.lights[1].spot_exponent, 10);
  EXPECT_EQ(w.lights[1].spot_cutoff, 30);
  EXPECT_EQ(w.lights[1].constant_attenuation, 0.5);
  EXPECT_EQ(w.lights[1].linear_attenuation, 0.25);
  EXPECT_EQ(w.lights[1].quadratic_attenuation, 0.125);

  ASSERT_EQ(w.meshes.size(), 2u);
  const MeshObject& m = w.meshes[0];
  EXPECT_EQ(m.name, "objects[0]");
  EXPECT_EQ(m.translation, (Vec3{-1.1, -0.5, -4.5}));
  EXPECT_EQ(m.rotation_axis, (Vec3{0, 1, 0}));
  EXPECT_EQ(m.rotation_degrees, 30);
  EXPECT_EQ(m.scale, (Vec3{1, 2, 3}));
  EXPECT_EQ(m.front_face, FrontFace::Cw);
  EXPECT_EQ(m.cull, FaceCull::FrontAndBack);
  EXPECT_EQ(m.shading, Shading::Flat);
  EXPECT_EQ(m.motion.velocity, (Vec3{1, 2, 3}));
  EXPECT_EQ(m.motion.acceleration, (Vec3{4, 5, 6}));
  EXPECT_EQ(m.motion.angular_velocity, 0.05);
  EXPECT_EQ(m.motion.axis, (Vec3{1, 0, 0}));
  ASSERT_EQ(m.primitives.size(), 1u);
  const Primitive& p = m.primitives[0];
  EXPECT_TRUE(p.lit);  // lights and no "lit": false
  EXPECT_FLOAT_EQ(float(p.material.diffuse[0]), 0.61424f);
  EXPECT_FLOAT_EQ(float(p.material.specular[1]), 0.626959f);
  EXPECT_FLOAT_EQ(float(p.material.emission[1]), 0.5f);
  EXPECT_EQ(p.material.shininess, 76.8);
  const MeshData& d = *p.data;
  ASSERT_EQ(d.positions.size(), 4u);
  EXPECT_EQ(d.positions[3], (std::array<float, 3>{1, 1, -3}));
  ASSERT_EQ(d.triangles.size(), 2u);
  EXPECT_EQ(d.triangles[1], (std::array<std::uint32_t, 3>{2, 1, 3}));
  EXPECT_EQ(d.normals.size(), 4u);
  EXPECT_EQ(d.colors[0], (std::array<float, 4>{1, 0, 0, 1}));  // 3 numbers: alpha 1
  EXPECT_EQ(d.colors[1], (std::array<float, 4>{0, 1, 0, 0.5f}));
  EXPECT_EQ(d.uvs[2], (std::array<float, 2>{0, 1}));  // as given (t = 0: the top row)

  const MeshObject& u = w.meshes[1];
  EXPECT_FALSE(u.primitives[0].lit);  // "lit": false overrides the lights
  EXPECT_EQ(u.primitives[0].color, (std::array<float, 4>{1, 0, 0, 1}));
  EXPECT_EQ(u.cull, FaceCull::Back);
  // No indices: the positions in threes.
  EXPECT_EQ(u.primitives[0].data->triangles, (std::vector<std::array<std::uint32_t, 3>>{{0, 1, 2}}));
  EXPECT_EQ(w.triangles(), 3);
  EXPECT_TRUE(w.files.empty());  // inline meshes read no file
}

TEST(WorldScene, DefaultsAreWorldHpps) {
  const Scene s = parse_scene(scene3d("{}"));
  const World& w = *s.world;
  const Camera def;
  EXPECT_EQ(w.camera.type, def.type);
  EXPECT_EQ(w.camera.yfov, 45);
  EXPECT_EQ(w.camera.near, 1);
  EXPECT_EQ(w.camera.far, 100);
  EXPECT_EQ(w.camera.target, (Vec3{0, 0, -1}));
  EXPECT_EQ(w.camera.up, (Vec3{0, 1, 0}));
  EXPECT_EQ(w.camera.aperture, 0);
  EXPECT_FALSE(w.camera.motion.moves());
  EXPECT_EQ(w.fps, 24);
  EXPECT_TRUE(w.lights.empty());
  EXPECT_FLOAT_EQ(float(w.light_model.ambient[0]), 0.2f);
  EXPECT_FALSE(w.light_model.local_viewer);
  const MeshObject& m = w.meshes[0];
  EXPECT_EQ(m.front_face, FrontFace::Ccw);
  EXPECT_EQ(m.cull, FaceCull::None);
  EXPECT_EQ(m.shading, Shading::Smooth);
  EXPECT_EQ(m.scale, (Vec3{1, 1, 1}));
  EXPECT_FALSE(m.moves());
  const Primitive& p = m.primitives[0];
  EXPECT_FALSE(p.lit);  // no lights: unlit
  EXPECT_EQ(p.color, (std::array<float, 4>{1, 1, 1, 1}));
  EXPECT_FALSE(p.texture);
  EXPECT_TRUE(p.data->normals.empty());
  EXPECT_TRUE(p.data->colors.empty());
  EXPECT_TRUE(p.data->uvs.empty());
  // An orthographic camera keeps xmag/ymag; 2D-style background/frames as ever.
  const Scene o = parse_scene(scene3d(R"({"type": "orthographic", "xmag": 32, "ymag": 24, "near": -1, "far": 1})"));
  EXPECT_EQ(o.world->camera.type, Projection::Orthographic);
  EXPECT_EQ(o.world->camera.xmag, 32);
  EXPECT_EQ(o.world->camera.ymag, 24);
  EXPECT_EQ(o.world->camera.near, -1);
}

TEST(WorldScene, AlwaysThreeChannels) {
  // Lit colours are not known until the pass: a 3D scene is RGB even with a grey background and white meshes.
  const Scene s = parse_scene(scene3d("{}", R"(, "background": 0.5)"));
  EXPECT_EQ(s.channels, 3);
  EXPECT_EQ(required_channels(s), 3);
}

TEST(WorldScene, LitWithLightsInGlsDefaultMaterial) {
  const Scene s = parse_scene(scene3d("{}", R"(, "lights": [{}])"));
  const Primitive& p = s.world->meshes[0].primitives[0];
  EXPECT_TRUE(p.lit);
  // glMaterial's defaults (OpenGL 1.x): ambient 0.2, diffuse 0.8, specular 0, emission 0, shininess 0.
  for (int k = 0; k < 3; ++k) {
    EXPECT_DOUBLE_EQ(p.material.ambient[k], 0.2);
    EXPECT_DOUBLE_EQ(p.material.diffuse[k], 0.8);
    EXPECT_EQ(p.material.specular[k], 0);
    EXPECT_EQ(p.material.emission[k], 0);
  }
  EXPECT_EQ(p.material.shininess, 0);
  // glLight's defaults for a light other than GL_LIGHT0... as world.hpp: (0, 0, 1, 0), white diffuse and specular.
  const Light& l = s.world->lights[0];
  EXPECT_EQ(l.position, (Vec4{0, 0, 1, 0}));
  EXPECT_EQ(l.spot_cutoff, 180);
  // "lit": true lights a mesh of a scene without lights (GL_LIGHTING with none enabled).
  EXPECT_TRUE(parse_scene(scene3d("{}", "", R"(, "lit": true)")).world->meshes[0].primitives[0].lit);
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

struct BadCase {
  const char* what;
  std::string json;
  const char* expect;  // in the message
};

TEST(WorldScene, RefusesEachBadInputWithItsPath) {
  const std::string nine_lights = R"(, "lights": [{}, {}, {}, {}, {}, {}, {}, {}, {}])";
  const BadCase cases[] = {
      {"near <= 0", scene3d(R"({"near": 0})"), "s.json: camera.near: expected near > 0 for a perspective camera, got 0"},
      {"near < 0", scene3d(R"({"near": -1})"), "camera.near: expected near > 0"},
      {"near >= far", scene3d(R"({"near": 2, "far": 2})"), "camera.far: expected far > near (near 2, far 2)"},
      {"far default below near", scene3d(R"({"near": 200})"), "camera.far: expected far > near (near 200, far 100) (the default)"},
      {"yfov 0", scene3d(R"({"yfov": 0})"), "camera.yfov: expected an angle in (0, 180) degrees, got 0"},
      {"yfov 180", scene3d(R"({"yfov": 180})"), "camera.yfov: expected an angle in (0, 180)"},
      {"target = position", scene3d(R"({"position": [1, 2, 3], "target": [1, 2, 3]})"), "camera.target: the target is the camera's position"},
      {"up parallel", scene3d(R"({"target": [0, -5, 0], "up": [0, 2, 0]})"), "camera.up: up is parallel to the view direction"},
      {"up zero", scene3d(R"({"up": [0, 0, 0]})"), "camera.up: expected a non-zero up direction"},
      {"xmag on a perspective camera", scene3d(R"({"xmag": 2})"), "camera.xmag: only for an orthographic camera"},
      {"ortho xmag 0", scene3d(R"({"type": "orthographic", "xmag": 0})"), "camera.xmag: expected a positive half width, got 0"},
      {"ortho aperture", scene3d(R"({"type": "orthographic", "aperture": 1})"), "camera.aperture: depth of field needs a perspective camera"},
      {"camera type", scene3d(R"({"type": "fisheye"})"), "camera.type: unknown value \"fisheye\" (expected one of: perspective, orthographic)"},
      {"camera key", scene3d(R"({"fov": 45})"), "camera.fov: unknown key"},
      {"focus 0", scene3d(R"({"focus": 0})"), "camera.focus: expected a positive number"},
      {"gltf camera without a glTF", scene3d(R"({"gltf": true})"), "camera.gltf: no glTF camera in the scene's meshes"},
      {"9 lights", scene3d("{}", nine_lights), "s.json: lights: 9 lights: at most 8 (GL_MAX_LIGHTS)"},
      {"directional light of no direction", scene3d("{}", R"(, "lights": [{"position": [0, 0, 0, 0]}])"),
       "lights[0].position: a directional light (w = 0) needs a non-zero direction"},
      {"spot cutoff", scene3d("{}", R"(, "lights": [{"spot_cutoff": 100}])"), "lights[0].spot_cutoff: expected an angle in [0, 90] degrees, or 180"},
      {"spot exponent", scene3d("{}", R"(, "lights": [{"spot_exponent": 129}])"), "lights[0].spot_exponent: expected a number in [0, 128]"},
      {"negative attenuation", scene3d("{}", R"(, "lights": [{"linear_attenuation": -1}])"), "lights[0].linear_attenuation: expected a non-negative number"},
      {"no attenuation", scene3d("{}", R"(, "lights": [{"position": [0, 0, 0, 1], "constant_attenuation": 0}])"),
       "lights[0]: constant, linear and quadratic attenuation are all 0"},
      {"light position size", scene3d("{}", R"(, "lights": [{"position": [0, 0, 1]}])"), "lights[0].position: expected an array of 4 numbers"},
      {"fps", scene3d("{}", R"(, "fps": 0)"), "fps: expected a positive number"},
      {"local_viewer", scene3d("{}", R"(, "light_model": {"local_viewer": 1})"), "light_model.local_viewer: expected true or false"},
      {"shininess", scene3d("{}", "", R"(, "material": {"shininess": 200})"), "objects[0].material.shininess: expected a number in [0, 128], got 200"},
      {"material key", scene3d("{}", "", R"(, "material": {"colour": 1})"), "objects[0].material.colour: unknown key"},
      {"index out of range", scene3d("{}", "", "").replace(scene3d("{}").find("[[0, 1, 2]]"), 11, "[[0, 1, 3]]"),
       "s.json: objects[0].indices[0][2]: index 3 out of range (3 positions)"},
      {"negative index", scene3d("{}").replace(scene3d("{}").find("[[0, 1, 2]]"), 11, "[[0, -1, 2]]"),
       "objects[0].indices[0][1]: index -1 out of range (3 positions)"},
      {"position beyond float", scene3d("{}").replace(scene3d("{}").find("[0, 0, -3]"), 10, "[0, 1e39, -3]"),
       "objects[0].positions[0][1]: beyond float range"},
      {"position overflow", scene3d("{}").replace(scene3d("{}").find("[0, 0, -3]"), 10, "[0, 1e400, -3]"),
       "objects[0].positions[0][1]: number overflow"},
      {"normals count", scene3d("{}", "", R"(, "normals": [[0, 0, 1]])"), "objects[0].normals: expected one per position: 1 for 3 positions"},
      {"colour of 2 numbers", scene3d("{}", "", R"(, "colors": [[1, 0], [1, 0], [1, 0]])"), "objects[0].colors[0]: expected an array of 3 or 4 numbers"},
      {"zero rotation axis", scene3d("{}", "", R"(, "rotation": [0, 0, 0, 30])"), "objects[0].rotation: expected [ax, ay, az, degrees] with a non-zero axis"},
      {"zero scale", scene3d("{}", "", R"(, "scale": [1, 0, 1])"), "objects[0].scale: a scale of 0"},
      {"cull", scene3d("{}", "", R"(, "cull": "both")"), "objects[0].cull: unknown value \"both\" (expected one of: none, back, front, front_and_back)"},
      {"motion axis", scene3d("{}", "", R"(, "motion": {"angular_velocity": 1, "axis": [0, 0, 0]})"), "objects[0].motion.axis: expected a non-zero direction"},
      {"camera motion turns", scene3d(R"({"motion": {"angular_velocity": 1}})"), "camera.motion.angular_velocity: unknown key"},
      {"texture without uvs", scene3d("{}", "", R"(, "texture": "none.png")"), "objects[0].texture: none.png: texture: "},
      {"animation on an inline mesh", scene3d("{}", "", R"(, "animation": 0)"), "objects[0].animation: only a glTF mesh has animations"},
      {"mesh file type", R"({"width": 8, "height": 8, "camera": {}, "objects": [{"type": "mesh", "path": "m.stl"}]})",
       "objects[0].path: expected a .obj, .gltf or .glb file, got \"m.stl\""},
      {"missing mesh file", R"({"width": 8, "height": 8, "camera": {}, "objects": [{"type": "mesh", "path": "teapot.obj"}]})",
       "s.json: objects[0].path: teapot.obj: no such file"},
      {"missing glTF file", R"({"width": 8, "height": 8, "camera": {}, "objects": [{"type": "mesh", "path": "m.glb"}]})",
       "objects[0].path: m.glb: no such file"},
      {"path and positions", R"({"width": 8, "height": 8, "camera": {}, "objects": [{"type": "mesh", "path": "m.obj", "positions": []}]})",
       "objects[0].positions: a mesh has either a \"path\" or inline \"positions\", not both"},
      {"no geometry", R"({"width": 8, "height": 8, "camera": {}, "objects": [{"type": "mesh"}]})",
       "objects[0]: a mesh needs a \"path\" (.obj, .gltf, .glb) or inline \"positions\""},
      {"2D type in a 3D scene", R"({"width": 8, "height": 8, "camera": {}, "objects": [{"type": "star", "center": [4, 4], "radius": 2, "spokes": 4}]})",
       "s.json: objects[0].type: \"star\" is not an object type of a 3D scene (one with a \"camera\" key): it draws \"mesh\" objects only"},
      {"mesh in a 2D scene", R"({"width": 8, "height": 8, "objects": [{"type": "mesh", "positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]]}]})",
       "s.json: objects[0].type: a mesh is drawn in a 3D scene only: give the scene a \"camera\" key"},
      {"lights in a 2D scene", R"({"width": 8, "height": 8, "lights": [], "objects": []})",
       "s.json: lights: only in a 3D scene (one with a \"camera\" key)"},
      {"camera not an object", R"({"width": 8, "height": 8, "camera": 1, "objects": []})", "s.json: camera: expected an object"},
  };
  for (const BadCase& c : cases) {
    const std::string e = error_of(c.json);
    EXPECT_NE(e.find(c.expect), std::string::npos) << c.what << ": got " << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << c.what << ": one line";
  }
}

TEST(WorldScene, TexturesReadThroughTheImageReader) {
  const std::string dir = testing::temp_dir("world_scene_texture");
  Image img(2, 1, 3);
  img.at(0, 0, 0) = 1.0f;         // red, then
  img.at(1, 0, 2) = 51 / 255.0f;  // a dark blue, stored as 8 bits
  write_image(dir + "/t.png", img);
  std::ofstream(dir + "/bad.png") << "not a PNG at all";
  const std::string uvs = R"(, "uvs": [[0, 0], [1, 0], [0, 1]])";
  const Scene s = parse_scene(scene3d("{}", "", uvs + R"(, "texture": {"path": "t.png", "wrap": "clamp"})"), dir);
  const Primitive& p = s.world->meshes[0].primitives[0];
  EXPECT_EQ(s.world->files, (std::vector<std::string>{dir + "/t.png"}));
  ASSERT_TRUE(p.texture);
  EXPECT_EQ(p.texture->width, 2);
  EXPECT_EQ(p.texture->height, 1);
  EXPECT_EQ(p.texture->wrap_s, Wrap::Clamp);
  EXPECT_EQ(p.texture->wrap_t, Wrap::Clamp);
  EXPECT_EQ(p.texture->texels[0], (std::array<float, 4>{1, 0, 0, 1}));
  EXPECT_EQ(p.texture->texels[1][0], 0.0f);
  EXPECT_FLOAT_EQ(p.texture->texels[1][2], 51 / 255.0f);
  EXPECT_EQ(p.texture->texels[1][3], 1.0f);
  EXPECT_EQ(parse_scene(scene3d("{}", "", uvs + R"(, "texture": "t.png")"), dir).world->meshes[0].primitives[0].texture->wrap_s,
            Wrap::Repeat);
  const std::string bad = error_of(scene3d("{}", "", uvs + R"(, "texture": "bad.png")"), dir);
  EXPECT_NE(bad.find("s.json: objects[0].texture: bad.png: texture: "), std::string::npos) << bad;
  EXPECT_EQ(bad.find('\n'), std::string::npos) << bad;
  const std::string missing = error_of(scene3d("{}", "", uvs + R"(, "texture": {"path": "gone.png"})"), dir);
  EXPECT_NE(missing.find("s.json: objects[0].texture.path: gone.png: texture: "), std::string::npos) << missing;
  // 2^26 + 8192 texels: refused from the header, before 1 GiB of pixels is read.
  std::ofstream(dir + "/huge.png", std::ios::binary) << png_header(8192, 8193);
  const std::string huge = error_of(scene3d("{}", "", uvs + R"(, "texture": "huge.png")"), dir);
  EXPECT_NE(huge.find("objects[0].texture: huge.png: 8192x8193 texels is beyond the bound of 67108864 for a texture"),
            std::string::npos) << huge;
  const std::string no_uvs = error_of(scene3d("{}", "", R"(, "texture": "t.png")"), dir);
  EXPECT_NE(no_uvs.find("objects[0].texture: objects[0] has no texture coordinates (uvs)"), std::string::npos) << no_uvs;
}

TEST(WorldScene, ThreeDKeysDoNotChangeA2DScene) {
  // The same 2D scene loads as before (no world) and its unknown keys are still refused.
  const Scene s = parse_scene(R"({"width": 8, "height": 8, "objects": [{"type": "polygon", "points": [[0, 0], [4, 0], [0, 4]]}]})");
  EXPECT_FALSE(s.is_3d());
  EXPECT_EQ(s.objects.size(), 1u);
  EXPECT_NE(error_of(R"({"width": 8, "height": 8, "objects": [], "lamps": []})").find("lamps: unknown key"), std::string::npos);
}

// Through the command: a bad 3D scene is exit status 2 with one line, and no
// output file.
TEST(WorldSceneCli, LoadErrorsExitTwoWithOneLine) {
  const std::string dir = testing::temp_dir("world_scene_cli");
  struct Case {
    std::string file, json, expect;
  } cases[] = {
      {"near.json", scene3d(R"({"near": 0})"), "camera.near: expected near > 0"},
      {"lights.json", scene3d("{}", R"(, "lights": [{}, {}, {}, {}, {}, {}, {}, {}, {}])"), "lights: 9 lights: at most 8"},
      {"obj.json", R"({"width": 8, "height": 8, "camera": {}, "objects": [{"type": "mesh", "path": "teapot.obj"}]})",
       "objects[0].path: teapot.obj: no such file"},
  };
  for (const Case& c : cases) {
    std::ofstream(dir + "/" + c.file) << c.json;
    const testing::CliResult r = testing::run_cli("render '" + dir + "/" + c.file + "' --out '" + dir + "/out.png' --quiet");
    EXPECT_EQ(r.status, 2) << c.file << ": " << r.err;
    EXPECT_NE(r.err.find(dir + "/" + c.file + ": " + c.expect), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir + "/out.png"));
  }
}

}  // namespace
}  // namespace accumcl
