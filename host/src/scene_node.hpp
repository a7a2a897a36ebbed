// The scene loader's JSON helper (nlohmann-json stays inside the scene
// loader: host/src/scene.cpp and host/src/world/scene_world.cpp include this).
#pragma once

#include "accumcl/error.hpp"
#include "accumcl/objects/object.hpp"

#include <nlohmann/json.hpp>

#include <array>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <set>
#include <span>
#include <string>
#include <utility>
#include <vector>

namespace accumcl::scene_json {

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
    check_keys(std::span<const char* const>(allowed.begin(), allowed.size()));
  }
  void check_keys(std::span<const char* const> allowed) const {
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
    // Colours are float on the device: 1e300 would become inf there (and inf
    // pixels in the image), so the float range is the bound.
    for (double v : c)
      if (std::abs(v) > std::numeric_limits<float>::max())
        fail("colour value " + json(v).dump() +
             " is beyond float range (at most about 3.4e38 in magnitude)");
    if (c.size() == 1) return {float(c[0]), float(c[0]), float(c[0])};
    return {float(c[0]), float(c[1]), float(c[2])};
  }

  // 3D scenes' values (host/src/world/scene_world.cpp).
  bool boolean() const {
    if (!value_.is_boolean()) fail("expected true or false");
    return value_.get<bool>();
  }
  // An array of exactly `n` finite numbers.
  template <std::size_t N>
  std::array<double, N> numbers() const {
    const std::string what = "expected an array of " + std::to_string(N) + " numbers";
    if (!value_.is_array() || value_.size() != N) fail(what);
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) {
      if (!value_[i].is_number()) fail(what);
      out[i] = value_[i].get<double>();
      if (!std::isfinite(out[i])) fail("expected an array of " + std::to_string(N) + " finite numbers");
    }
    return out;
  }
  // The elements of an array, each with its path ("objects[2].indices[7]").
  std::size_t size() const { return value_.is_array() ? value_.size() : 0; }
  Node element(std::size_t i) const { return Node(value_[i], path_ + "[" + std::to_string(i) + "]"); }
  void expect_array(const std::string& what) const {
    if (!value_.is_array()) fail("expected " + what);
  }

 private:
  const json& value_;
  std::string path_;
};

}  // namespace accumcl::scene_json
