// The scene loader: JSON (nlohmann-json, included only here) to a plain Scene.
// Every error names the JSON path and what was expected.
#include "accumcl/scene.hpp"

#include "accumcl/error.hpp"
#include "accumcl/frames.hpp"
#include "scene_node.hpp"
#include "world/scene_world.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <fstream>
#include <set>
#include <span>
#include <utility>
#include <variant>
#include <sstream>

namespace accumcl {
namespace {

using json = nlohmann::json;
using scene_json::Node;

Motion parse_motion(const Node& n) {
  n.check_keys({"velocity", "acceleration", "angular_velocity", "angular_acceleration"});
  Motion m;
  if (n.has("velocity")) m.velocity = n.at("velocity").vec2();
  if (n.has("acceleration")) m.acceleration = n.at("acceleration").vec2();
  if (n.has("angular_velocity")) m.angular_velocity = n.at("angular_velocity").number();
  if (n.has("angular_acceleration")) m.angular_acceleration = n.at("angular_acceleration").number();
  return m;
}

// An object's fields for its type's parse(), over the JSON object `n`.
class JsonFields final : public ObjectFields {
 public:
  JsonFields(const Node& n, const std::string& base_dir) : n_(n), base_dir_(base_dir) {}

  bool has(const char* key) const override { return n_.has(key); }
  std::string text(const char* key) const override { return n_.at(key).value().dump(); }
  std::string string(const char* key) const override { return n_.at(key).string(); }
  double number(const char* key) const override { return n_.at(key).number(); }
  double positive(const char* key) const override { return n_.at(key).positive(); }
  double non_negative(const char* key) const override { return n_.at(key).non_negative(); }
  std::int64_t integer(const char* key) const override { return n_.at(key).integer(); }
  Vec2 vec2(const char* key) const override { return n_.at(key).vec2(); }
  std::vector<Vec2> points(const char* key, std::size_t min) const override {
    const Node pts = n_.at(key);
    if (!pts.value().is_array() || pts.value().size() < min)
      pts.fail("expected an array of at least " + std::to_string(min) + " points");
    std::vector<Vec2> out;
    for (std::size_t i = 0; i < pts.value().size(); ++i)
      out.push_back(Node(pts.value()[i], pts.path() + "[" + std::to_string(i) + "]").vec2());
    return out;
  }
  Image image(const char* key) const override {
    const Node p = n_.at(key);
    std::filesystem::path full(p.string());
    if (full.is_relative()) full = std::filesystem::path(base_dir_) / full;
    try {
      return read_image(full.string());
    } catch (const InputError& e) {
      p.fail(e.what());
    }
  }
  [[noreturn]] void fail(const char* key, const std::string& what) const override {
    n_.at(key).fail(what);
  }

 private:
  const Node& n_;
  const std::string& base_dir_;
};

// Tries each type of the Shape variant in turn; the one named `type` parses.
template <std::size_t I = 0>
bool parse_shape(const std::string& type, const Node& n, const std::string& base_dir,
                 SceneObject& o) {
  if constexpr (I < std::variant_size_v<Shape>) {
    using T = std::variant_alternative_t<I, Shape>;
    if (type != T::kName) return parse_shape<I + 1>(type, n, base_dir, o);
    n.check_keys(T::kKeys);
    o.shape = T::parse(JsonFields(n, base_dir), o.position);
    return true;
  } else {
    return false;
  }
}

template <std::size_t... I>
std::vector<std::string> shape_names(std::index_sequence<I...>) {
  return {std::variant_alternative_t<I, Shape>::kName...};
}

// "fence, star, wheel, polygon or image"
std::string type_names() {
  const std::vector<std::string> names =
      shape_names(std::make_index_sequence<std::variant_size_v<Shape>>{});
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i)
    out += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  return out;
}

SceneObject parse_object(const Node& n, const std::string& base_dir) {
  n.expect_object();
  const std::string type = n.at("type").string();
  SceneObject o;
  if (type == "mesh") n.at("type").fail("a mesh is drawn in a 3D scene only: give the scene a \"camera\" key");
  if (!parse_shape(type, n, base_dir, o))
    n.at("type").fail("unknown object type \"" + type + "\" (expected " + type_names() + ")");
  // Common keys: color, angle (degrees), motion.
  if (n.has("color")) o.color = n.at("color").color();
  if (n.has("angle")) o.angle = n.at("angle").number() / 360.0;
  if (n.has("motion")) o.motion = parse_motion(n.at("motion"));
  return o;
}

int side_of(const Node& n) {
  // The real range first: 1e30 is out of it, whatever integer() would say.
  if (n.value().is_number() && !(std::abs(n.value().get<double>()) <= kMaxSceneSide))
    n.fail("expected an integer in [1, " + std::to_string(kMaxSceneSide) + "], got " + n.value().dump());
  const std::int64_t v = n.integer();
  if (v < 1 || v > kMaxSceneSide)
    n.fail("expected an integer in [1, " + std::to_string(kMaxSceneSide) + "], got " +
           n.value().dump());
  return static_cast<int>(v);
}

}  // namespace

const char* SceneObject::type_name() const {
  return std::visit([](const auto& shape) { return std::decay_t<decltype(shape)>::kName; }, shape);
}

int required_channels(const Scene& scene) {
  if (scene.is_3d()) return 3;  // lit colours are known only in the pass
  auto grey = [](const std::array<float, 3>& c) { return c[0] == c[1] && c[1] == c[2]; };
  bool colour = !grey(scene.background);
  for (const SceneObject& o : scene.objects)
    colour = colour || std::visit([&](const auto& shape) { return shape.coloured(o.color); }, o.shape);
  return colour ? 3 : 1;
}

// The JSON path the parser has reached, from its events, so that a failure
// inside the parser (a number beyond double range) and a key given twice
// (which nlohmann-json would silently let the last one win) name it.
class PathTracker {
 public:
  bool operator()(int /*depth*/, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
        frames_.push_back({false, "", 0, {}});
        break;
      case json::parse_event_t::array_start:
        frames_.push_back({true, "", 0, {}});
        break;
      case json::parse_event_t::key: {
        Frame& f = frames_.back();
        f.key = parsed.get<std::string>();
        if (!f.keys.insert(f.key).second)
          throw InputError(path() + ": key given twice (remove one; JSON would keep only the last)");
        break;
      }
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        frames_.pop_back();
        if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
        break;
      case json::parse_event_t::value:
        if (!frames_.empty() && frames_.back().array) ++frames_.back().index;
        break;
    }
    return true;
  }
  // "objects[2].color[1]": the value being read.
  std::string path() const {
    std::string p;
    for (const Frame& f : frames_) {
      if (f.array) p.append("[").append(std::to_string(f.index)).append("]");
      else if (!f.key.empty()) p.append(p.empty() ? "" : ".").append(f.key);
    }
    return p;
  }

 private:
  struct Frame {
    bool array;
    std::string key;        // object: the key of the value being read
    std::size_t index;      // array: the index of the element being read
    std::set<std::string> keys;  // object: the keys seen
  };
  std::vector<Frame> frames_;
};

Scene parse_scene(const std::string& text, const std::string& base_dir, const std::string& name) {
  json doc;
  PathTracker tracker;
  try {
    doc = json::parse(text, std::ref(tracker));
  } catch (const json::parse_error& e) {
    std::string what = e.what();
    if (auto p = what.find("parse error"); p != std::string::npos) what = what.substr(p);
    throw InputError(name + ": invalid JSON: " + what);
  } catch (const json::out_of_range& e) {
    // "number overflow parsing '1e400'": a number beyond double range.
    std::string what = e.what();
    if (auto p = what.find("number overflow"); p != std::string::npos) what = what.substr(p);
    const std::string where = tracker.path();
    throw InputError(name + ": " + (where.empty() ? "" : where + ": ") + what +
                     " (beyond double range, about 1.8e308)");
  } catch (const InputError& e) {
    throw InputError(name + ": " + e.what());
  }
  try {
    const Node root(doc, "");
    root.check_keys({"width", "height", "frames", "background", "objects", "camera", "light_model", "lights", "fps"});
    Scene s;
    s.width = side_of(root.at("width"));
    s.height = side_of(root.at("height"));
    if (std::int64_t(s.width) * s.height > kMaxScenePixels)
      root.fail("width x height = " + std::to_string(std::int64_t(s.width) * s.height) +
                " pixels is too large (at most " + std::to_string(kMaxScenePixels) + ")");
    if (root.has("frames")) {
      const Node f = root.at("frames");
      if (!f.value().is_array() || f.value().size() != 2)
        f.fail("expected an array of 2 integers [first, last]");
      for (int k = 0; k < 2; ++k) {
        const Node n(f.value()[static_cast<std::size_t>(k)], f.path() + "[" + std::to_string(k) + "]");
        const std::int64_t v = n.integer();
        if (v < -kMaxFrameNumber || v > kMaxFrameNumber)
          n.fail("frame numbers are at most " + max_frame_number_text() + " in magnitude, got " +
                 std::to_string(v));
        (k == 0 ? s.first_frame : s.last_frame) = v;
      }
      if (s.last_frame < s.first_frame) f.fail("expected first <= last");
    }
    if (root.has("background")) s.background = root.at("background").color();
    // A 3D scene: camera, lights and meshes (host/src/world/scene_world.cpp).
    if (root.has("camera")) {
      s.world = parse_world(root, base_dir);
      s.channels = 3;
      return s;
    }
    for (const char* key : kWorldKeys)
      if (root.has(key)) root.at(key).fail("only in a 3D scene (one with a \"camera\" key)");
    const Node objs = root.at("objects");
    if (!objs.value().is_array()) objs.fail("expected an array of objects");
    for (std::size_t i = 0; i < objs.value().size(); ++i)
      s.objects.push_back(
          parse_object(Node(objs.value()[i], "objects[" + std::to_string(i) + "]"), base_dir));
    // The bounds that need the scene's size, each type's own (a fence's
    // finest period), where the type has one.
    for (std::size_t i = 0; i < s.objects.size(); ++i)
      std::visit(
          [&](const auto& shape) {
            if constexpr (requires { shape.check_in_scene(s.width, s.height); }) {
              const SceneCheck c = shape.check_in_scene(s.width, s.height);
              if (!c.what.empty()) Node(objs.value()[i], "objects[" + std::to_string(i) + "]").at(c.key.c_str()).fail(c.what);
            }
          },
          s.objects[i].shape);
    s.channels = required_channels(s);
    return s;
  } catch (const InputError& e) {
    throw InputError(name + ": " + e.what());
  } catch (const json::exception& e) {
    throw InputError(name + ": " + e.what());
  }
}

Scene load_scene(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!std::filesystem::exists(path)) throw InputError(path + ": no such file");
  if (!in) throw InputError(path + ": cannot open scene file");
  std::ostringstream text;
  text << in.rdbuf();
  std::string dir = std::filesystem::path(path).parent_path().string();
  if (dir.empty()) dir = ".";
  return parse_scene(text.str(), dir, path);
}

}  // namespace accumcl
