// The scene loader: JSON (nlohmann-json, included only here) to a plain Scene.
// Every error names the JSON path and what was expected.
#include "accumcl/scene.hpp"

#include "accumcl/error.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace accumcl {
namespace {

using json = nlohmann::json;

// A JSON value and the path that reached it, for error messages.
class Node {
 public:
  Node(const json& value, std::string path) : value_(value), path_(std::move(path)) {}

  const json& value() const { return value_; }
  const std::string& path() const { return path_; }

  [[noreturn]] void fail(const std::string& what) const {
    throw InputError(path_.empty() ? what : path_ + ": " + what);
  }

  std::string child_path(const std::string& key) const {
    return path_.empty() ? key : path_ + "." + key;
  }

  void expect_object() const {
    if (!value_.is_object()) fail("expected an object");
  }

  // Every key must be one of `allowed` ("comment" is always allowed).
  void check_keys(std::initializer_list<const char*> allowed) const {
    expect_object();
    std::set<std::string> ok(allowed.begin(), allowed.end());
    ok.insert("comment");
    for (auto it = value_.begin(); it != value_.end(); ++it)
      if (!ok.count(it.key())) {
        std::string list;
        for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
        Node(value_, child_path(it.key())).fail("unknown key (expected one of: " + list + ")");
      }
  }

  bool has(const char* key) const { return value_.contains(key); }
  Node at(const char* key) const {
    if (!value_.contains(key)) Node(value_, child_path(key)).fail("missing (required)");
    return Node(value_.at(key), child_path(key));
  }

  double number() const {
    if (!value_.is_number()) fail("expected a number");
    const double v = value_.get<double>();
    if (!std::isfinite(v)) fail("expected a finite number");
    return v;
  }
  double positive() const {
    const double v = number();
    if (!(v > 0)) fail("expected a positive number, got " + value_.dump());
    return v;
  }
  double non_negative() const {
    const double v = number();
    if (v < 0) fail("expected a non-negative number, got " + value_.dump());
    return v;
  }
  std::int64_t integer() const {
    constexpr double kLimit = 9007199254740992.0;  // 2^53: beyond, no scene value makes sense
    if (value_.is_number_unsigned() && value_.get<std::uint64_t>() > std::uint64_t(kLimit))
      fail("expected an integer of at most 2^53, got " + value_.dump());
    if (value_.is_number_integer()) return value_.get<std::int64_t>();
    if (!value_.is_number_float()) fail("expected an integer");
    const double v = value_.get<double>();
    if (!(std::fabs(v) <= kLimit)) fail("expected an integer of at most 2^53, got " + value_.dump());
    if (std::floor(v) != v) fail("expected an integer");
    return static_cast<std::int64_t>(v);
  }
  std::string string() const {
    if (!value_.is_string()) fail("expected a string");
    return value_.get<std::string>();
  }
  Vec2 vec2() const {
    if (!value_.is_array() || value_.size() != 2 || !value_[0].is_number() ||
        !value_[1].is_number())
      fail("expected an array of 2 numbers");
    const Vec2 v{value_[0].get<double>(), value_[1].get<double>()};
    if (!std::isfinite(v.x) || !std::isfinite(v.y)) fail("expected an array of 2 finite numbers");
    return v;
  }
  // A colour: a number (grey) or an array of 1 or 3 numbers.
  std::array<float, 3> color() const {
    const char* what = "expected a number or an array of 1 or 3 numbers";
    std::vector<double> c;
    if (value_.is_number()) {
      c.push_back(value_.get<double>());
    } else if (value_.is_array() && (value_.size() == 1 || value_.size() == 3)) {
      for (const json& e : value_) {
        if (!e.is_number()) fail(what);
        c.push_back(e.get<double>());
      }
    } else {
      fail(what);
    }
    for (double v : c)
      if (!std::isfinite(v)) fail("expected finite colour values");
    if (c.size() == 1) return {float(c[0]), float(c[0]), float(c[0])};
    return {float(c[0]), float(c[1]), float(c[2])};
  }

 private:
  const json& value_;
  std::string path_;
};

Motion parse_motion(const Node& n) {
  n.check_keys({"velocity", "acceleration", "angular_velocity", "angular_acceleration"});
  Motion m;
  if (n.has("velocity")) m.velocity = n.at("velocity").vec2();
  if (n.has("acceleration")) m.acceleration = n.at("acceleration").vec2();
  if (n.has("angular_velocity")) m.angular_velocity = n.at("angular_velocity").number();
  if (n.has("angular_acceleration")) m.angular_acceleration = n.at("angular_acceleration").number();
  return m;
}

int spokes_of(const Node& n) {
  const std::int64_t s = n.integer();
  if (s < 1) n.fail("expected an integer >= 1, got " + n.value().dump());
  if (s > 100000) n.fail("expected at most 100000 spokes, got " + n.value().dump());
  return static_cast<int>(s);
}

// Common keys: color, angle (degrees), motion.
void parse_common(const Node& n, SceneObject& o) {
  if (n.has("color")) o.color = n.at("color").color();
  if (n.has("angle")) o.angle = n.at("angle").number() / 360.0;
  if (n.has("motion")) o.motion = parse_motion(n.at("motion"));
}

SceneObject parse_object(const Node& n, const std::string& base_dir) {
  n.expect_object();
  const std::string type = n.at("type").string();
  SceneObject o;
  if (type == "fence") {
    n.check_keys({"type", "period", "duty", "color", "position", "angle", "motion"});
    o.type = ObjectType::Fence;
    o.period = n.at("period").positive();
    if (n.has("duty")) {
      const Node d = n.at("duty");
      o.duty = d.number();
      if (o.duty < 0 || o.duty > 1) d.fail("expected a number in [0, 1], got " + d.value().dump());
    }
    if (n.has("position")) o.position = n.at("position").vec2();
  } else if (type == "star") {
    n.check_keys({"type", "center", "radius", "spokes", "color", "angle", "motion"});
    o.type = ObjectType::Star;
    o.position = n.at("center").vec2();
    o.radius = n.at("radius").positive();
    o.spokes = spokes_of(n.at("spokes"));
  } else if (type == "wheel") {
    n.check_keys({"type", "center", "radius", "spokes", "spoke_width", "rim_width", "hub_radius",
                  "color", "angle", "motion"});
    o.type = ObjectType::Wheel;
    o.position = n.at("center").vec2();
    o.radius = n.at("radius").positive();
    o.spokes = spokes_of(n.at("spokes"));
    o.spoke_width = n.has("spoke_width") ? n.at("spoke_width").positive() : o.radius / 16.0;
    o.rim_width = n.has("rim_width") ? n.at("rim_width").non_negative() : o.radius / 12.0;
    o.hub_radius = n.has("hub_radius") ? n.at("hub_radius").non_negative() : o.spoke_width;
    if (o.rim_width > o.radius) n.at("rim_width").fail("expected at most the radius");
  } else if (type == "polygon") {
    n.check_keys({"type", "points", "center", "color", "angle", "motion"});
    o.type = ObjectType::Polygon;
    const Node pts = n.at("points");
    if (!pts.value().is_array() || pts.value().size() < 3)
      pts.fail("expected an array of at least 3 points");
    std::vector<Vec2> abs;
    for (std::size_t i = 0; i < pts.value().size(); ++i)
      abs.push_back(Node(pts.value()[i], pts.path() + "[" + std::to_string(i) + "]").vec2());
    if (n.has("center")) {
      o.position = n.at("center").vec2();
    } else {
      for (const Vec2& p : abs) {
        o.position.x += p.x / double(abs.size());
        o.position.y += p.y / double(abs.size());
      }
    }
    for (const Vec2& p : abs) o.points.push_back({p.x - o.position.x, p.y - o.position.y});
  } else if (type == "image") {
    n.check_keys({"type", "path", "position", "angle", "motion"});
    o.type = ObjectType::Image;
    const Node p = n.at("path");
    o.path = p.string();
    std::filesystem::path full(o.path);
    if (full.is_relative()) full = std::filesystem::path(base_dir) / full;
    try {
      o.image = read_image(full.string());
    } catch (const InputError& e) {
      p.fail(e.what());
    }
    if (o.image.channels > 4) p.fail("expected an image of 1 to 4 channels");
    if (std::int64_t(o.image.width) * o.image.height > kMaxScenePixels) p.fail("image too large");
    // `position` is the top-left corner in the file; keep the centre.
    Vec2 corner;
    if (n.has("position")) corner = n.at("position").vec2();
    o.position = {corner.x + 0.5 * o.image.width, corner.y + 0.5 * o.image.height};
  } else {
    n.at("type").fail("unknown object type \"" + type +
                      "\" (expected fence, star, wheel, polygon or image)");
  }
  parse_common(n, o);
  return o;
}

int side_of(const Node& n) {
  const std::int64_t v = n.integer();
  if (v < 1 || v > kMaxSceneSide)
    n.fail("expected an integer in [1, " + std::to_string(kMaxSceneSide) + "], got " +
           n.value().dump());
  return static_cast<int>(v);
}

}  // namespace

std::string to_string(ObjectType type) {
  switch (type) {
    case ObjectType::Fence: return "fence";
    case ObjectType::Star: return "star";
    case ObjectType::Wheel: return "wheel";
    case ObjectType::Polygon: return "polygon";
    case ObjectType::Image: return "image";
  }
  return "?";
}

int required_channels(const Scene& scene) {
  auto grey = [](const std::array<float, 3>& c) { return c[0] == c[1] && c[1] == c[2]; };
  bool colour = !grey(scene.background);
  for (const SceneObject& o : scene.objects) {
    if (o.type == ObjectType::Image) {
      if (o.image.channels >= 3) colour = true;
    } else if (!grey(o.color)) {
      colour = true;
    }
  }
  return colour ? 3 : 1;
}

Scene parse_scene(const std::string& text, const std::string& base_dir, const std::string& name) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    std::string what = e.what();
    if (auto p = what.find("parse error"); p != std::string::npos) what = what.substr(p);
    throw InputError(name + ": invalid JSON: " + what);
  }
  try {
    const Node root(doc, "");
    root.check_keys({"width", "height", "frames", "background", "objects"});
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
      s.first_frame = Node(f.value()[0], f.path() + "[0]").integer();
      s.last_frame = Node(f.value()[1], f.path() + "[1]").integer();
      if (s.last_frame < s.first_frame) f.fail("expected first <= last");
    }
    if (root.has("background")) s.background = root.at("background").color();
    const Node objs = root.at("objects");
    if (!objs.value().is_array()) objs.fail("expected an array of objects");
    for (std::size_t i = 0; i < objs.value().size(); ++i)
      s.objects.push_back(
          parse_object(Node(objs.value()[i], "objects[" + std::to_string(i) + "]"), base_dir));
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
