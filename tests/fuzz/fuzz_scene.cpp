// libFuzzer target: the scene JSON parser, parse_scene (docs/render.md,
// "Scenes"). An accepted scene has sides in [1, kMaxSceneSide], first <=
// last, finite colours and a channel count of 1 or 3.
//
// 3D scenes (a `camera` key) are checked too: a camera that projects, every
// index naming a position, every value finite, the bounds of world.hpp.
//
// Image objects and meshes read their file: paths resolve against a scratch
// directory holding one small image, img.png, a triangle as m.obj and as
// m.gltf (with a camera "cam"), made at start-up; an input naming
// any string with a '/' or '\' in it is skipped, so that no run reads a file
// outside that directory (/dev/zero, a FIFO).
#include "fuzz_common.hpp"

#include "accumcl/scene.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <unistd.h>

using namespace accumcl;

namespace {

std::string g_base_dir;

bool names_a_path(const nlohmann::json& j) {
  if (j.is_string()) return j.get_ref<const std::string&>().find_first_of("/\\") != std::string::npos;
  if (j.is_structured())
    for (const auto& e : j)
      if (names_a_path(e)) return true;
  if (j.is_object())
    for (const auto& [k, v] : j.items())
      if (k.find_first_of("/\\") != std::string::npos) return true;
  return false;
}

bool finite(const std::array<float, 3>& c) {
  return std::isfinite(c[0]) && std::isfinite(c[1]) && std::isfinite(c[2]);
}

template <class List>
bool all_finite(const List& list) {
  for (const auto& row : list)
    for (float v : row)
      if (!std::isfinite(v)) return false;
  return true;
}

void check_world(const World& w, const std::string& text) {
  const Camera& c = w.camera;
  FUZZ_CHECK(c.far > c.near, text);
  if (c.type == Projection::Perspective) FUZZ_CHECK(c.near > 0 && c.yfov > 0 && c.yfov < 180, text);
  else FUZZ_CHECK(c.xmag > 0 && c.ymag > 0 && c.aperture == 0, text);
  FUZZ_CHECK(w.lights.size() <= std::size_t(kMaxLights), text);
  FUZZ_CHECK(w.fps > 0 && std::isfinite(w.fps), text);
  FUZZ_CHECK(w.triangles() <= kMaxWorldTriangles, text);
  for (const MeshObject& m : w.meshes)
    for (const Primitive& p : m.primitives) {
      FUZZ_CHECK(p.data != nullptr, text);
      const MeshData& d = *p.data;
      FUZZ_CHECK(all_finite(d.positions) && all_finite(d.normals) && all_finite(d.colors) && all_finite(d.uvs), text);
      for (const auto& t : d.triangles)
        for (std::uint32_t i : t) FUZZ_CHECK(i < d.positions.size(), text);
      if (p.texture) FUZZ_CHECK(!d.uvs.empty(), text);
      if (p.node >= 0) FUZZ_CHECK(m.nodes && std::size_t(p.node) < m.nodes->size(), text);
    }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("accumcl_fuzz_scene." + std::to_string(::getpid()));
  fs::create_directories(dir);
  Image im(2, 2, 3, 0.5f);
  im.at(1, 1, 0) = 1.0f;
  write_image((dir / "img.png").string(), im);
  std::ofstream(dir / "m.obj") << "v 0 0 -2\nv 1 0 -2\nv 0 1 -2\nvt 0 0\nvn 0 0 1\nf 1/1/1 2/1/1 3/1/1\n";
  std::ofstream(dir / "m.gltf")
      << R"({"asset":{"version":"2.0"},"buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,)"
         R"(AAAAAAAAAAAAAADAAACAPwAAAAAAAADAAAAAAAAAgD8AAADA"}],"bufferViews":[{"buffer":0,"byteLength":36}],)"
         R"("accessors":[{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3"}],)"
         R"("meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],"cameras":[{"type":"perspective","name":"cam",)"
         R"("perspective":{"yfov":0.8,"znear":0.5,"zfar":10}}],"nodes":[{"mesh":0},{"camera":0,"translation":[0,0,1]}],)"
         R"("scenes":[{"nodes":[0,1]}],"scene":0})";
  g_base_dir = dir.string();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text = fuzz::text_of(data, size);
  try {
    if (names_a_path(nlohmann::json::parse(text))) return 0;
  } catch (const nlohmann::json::exception&) {
    // Not JSON to nlohmann's default parser: parse_scene must refuse it too.
  }
  Scene s;
  if (!fuzz::accepts([&] { s = parse_scene(text, g_base_dir, "fuzz.json"); })) return 0;
  FUZZ_CHECK(s.width >= 1 && s.width <= kMaxSceneSide && s.height >= 1 && s.height <= kMaxSceneSide,
             text);
  FUZZ_CHECK(s.first_frame <= s.last_frame, text);
  FUZZ_CHECK(s.channels == 1 || s.channels == 3, text);
  FUZZ_CHECK(s.channels == required_channels(s), text);
  FUZZ_CHECK(finite(s.background), text);
  if (s.is_3d()) {
    FUZZ_CHECK(s.objects.empty() && s.channels == 3, text);
    check_world(*s.world, text);
  }
  for (const SceneObject& o : s.objects) {
    FUZZ_CHECK(finite(o.color), text);
    FUZZ_CHECK(std::isfinite(o.position.x) && std::isfinite(o.position.y) && std::isfinite(o.angle), text);
    FUZZ_CHECK(o.type_name() != nullptr, text);
  }
  return 0;
}
