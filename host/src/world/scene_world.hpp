// The 3D part of a scene file (a scene with a `camera` key): camera, lights,
// light model, fps and the `"type": "mesh"` objects, into a World
// (accumcl/world.hpp). Called by parse_scene (host/src/scene.cpp), whose
// JSON helper it shares; keys and defaults: docs/render.md, "3D scenes".
#pragma once

#include "accumcl/world.hpp"
#include "../scene_node.hpp"

#include <memory>
#include <string>

namespace accumcl {

// The root's keys that only a 3D scene has (besides "camera").
inline constexpr const char* kWorldKeys[] = {"light_model", "lights", "fps"};

// `root` is the scene's object; mesh files and textures are relative to
// `base_dir`. Throws InputError naming the JSON path (and the file and its
// element for a mesh file's problem).
std::shared_ptr<const World> parse_world(const scene_json::Node& root, const std::string& base_dir);

}  // namespace accumcl
