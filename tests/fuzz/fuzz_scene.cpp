// libFuzzer target: the scene JSON parser, parse_scene (docs/render.md,
// "Scenes"). An accepted scene has sides in [1, kMaxSceneSide], first <=
// last, finite colours and a channel count of 1 or 3.
//
// Image objects read their file: paths resolve against a scratch directory
// holding one small image, img.png (made at start-up), and an input naming
// any string with a '/' or '\' in it is skipped, so that no run reads a file
// outside that directory (/dev/zero, a FIFO).
#include "fuzz_common.hpp"

#include "accumcl/scene.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>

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

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("accumcl_fuzz_scene." + std::to_string(::getpid()));
  fs::create_directories(dir);
  Image im(2, 2, 3, 0.5f);
  im.at(1, 1, 0) = 1.0f;
  write_image((dir / "img.png").string(), im);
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
  for (const SceneObject& o : s.objects) {
    FUZZ_CHECK(finite(o.color), text);
    FUZZ_CHECK(std::isfinite(o.position.x) && std::isfinite(o.position.y) && std::isfinite(o.angle), text);
    FUZZ_CHECK(o.type_name() != nullptr, text);
  }
  return 0;
}
