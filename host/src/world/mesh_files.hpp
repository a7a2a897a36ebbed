// Mesh files for 3D scenes (docs/render.md, "3D scenes"): Wavefront OBJ
// through tinyobjloader (obj_file.cpp), glTF 2.0 through tinygltf
// (gltf_file.cpp), each read into the World's plain description. Every
// problem is an InputError of one line naming the file (as the scene gave it)
// and the element: "teapot.obj: line 1207: index 5003 out of range (4998
// vertices)", "model.gltf: accessors[3]: ...".
#pragma once

#include "accumcl/world.hpp"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace accumcl {

// A camera a glTF file holds, at its node.
struct FileCamera {
  std::string name;       // the camera's name, else its node's
  std::string node_name;  // the node's
  int node = -1;
  Camera camera;          // type, yfov (degrees), xmag, ymag, near, far
  bool infinite = false;  // a perspective camera without zfar
};

// One glTF animation: its channels, each with the node it moves.
struct FileAnimation {
  std::string name;
  std::vector<std::pair<int, AnimationChannel>> channels;
};

struct MeshFile {
  std::vector<Primitive> primitives;  // lit = false; the scene decides (scene_world.cpp)
  std::vector<bool> marked_unlit;     // per primitive: KHR_materials_unlit
  // glTF: every node of the file (parent set, no channels yet).
  std::vector<GltfNode> nodes;
  std::vector<FileCamera> cameras;
  std::vector<FileAnimation> animations;
  std::int64_t triangles = 0;  // summed over primitives
  std::vector<std::string> files;  // every file read, as opened (World::files)
  std::vector<std::string> notes;  // what was left out (World::notes)
};

// `path` is opened, `name` goes in front of messages; at most
// `max_triangles` triangles (else an InputError before the bulk is read).
MeshFile load_obj(const std::string& path, const std::string& name, std::int64_t max_triangles);
MeshFile load_gltf(const std::string& path, const std::string& name, std::int64_t max_triangles);

// A texture from an image file (read_image: 8-bit k -> k/255): grey, grey +
// alpha, RGB or RGBA texels; InputError "NAME: ..." when it cannot be read or
// holds more than kMaxTextureTexels texels.
std::shared_ptr<Texture> read_texture(const std::string& path, const std::string& name, Wrap wrap_s,
                                      Wrap wrap_t);
// The texture from decoded 8- or 16-bit texels (components 1 to 4).
std::shared_ptr<Texture> texture_from_texels(const std::string& name, int width, int height, int components,
                                             int bits, const unsigned char* data, Wrap wrap_s, Wrap wrap_t);

// "more than N triangles (...)": the bound's words, for `max_triangles` left of it.
std::string triangle_bound_text(std::int64_t max_triangles);

// Throws "WHERE: ..." unless every value is finite and every index names a
// position.
void check_mesh(const MeshData& mesh, const std::string& where);

}  // namespace accumcl
