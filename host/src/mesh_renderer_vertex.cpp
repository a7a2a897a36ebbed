// The triangle pipeline's pass renderer wired to a 3D scene's world: its
// triangles from the host's vertex stage (vertex_stage_mesh), its boxes from
// mesh_screen_bounds, its texture table (accumcl/mesh_pipeline.hpp).
#include "accumcl/mesh_renderer.hpp"

namespace accumcl {

MeshSceneInfo mesh_scene_info(const Scene& scene) {
  const World& world = *scene.world;
  MeshSceneInfo info;
  info.meshes = static_cast<int>(world.meshes.size());
  for (const MeshObject& m : world.meshes) info.moving.push_back(m.moves());
  info.camera_moves = world.camera.motion.moves();
  info.textures = texture_table(world);
  const World* w = &world;
  const int width = scene.width, height = scene.height;
  info.bounds = [w, width, height](int mesh, const PassView& view) {
    return mesh_screen_bounds(*w, mesh, width, height, view);
  };
  return info;
}

MeshTriangleSource vertex_stage_source(const Scene& scene) {
  const World* w = scene.world.get();
  const int width = scene.width, height = scene.height;
  return [w, width, height](int mesh, const PassView& view, std::vector<ScreenTriangle>& out,
                            PipelineStats& stats) {
    vertex_stage_mesh(*w, mesh, width, height, view, out, stats);
  };
}

}  // namespace accumcl
