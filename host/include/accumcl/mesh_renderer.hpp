// The triangle pipeline's pass renderer (accumcl/pass_renderer.hpp): 3D
// scenes' passes through the host's vertex stage (accumcl/mesh_pipeline.hpp)
// into ScreenTriangles, binned per pass into 16 x 16 px tiles on the host,
// and rasterized by kernels/mesh_raster.cl (its arithmetic in
// kernels/mesh_raster.h, which the C++ reference below compiles too), then
// stored, ACCUMulated or summed as the 2D rasterizer's passes are
// (kernels/raster_store.cl). docs/render.md, "The triangle pipeline:
// rasterizer".
#pragma once

#include "accumcl/mesh_pipeline.hpp"
#include "accumcl/pass_renderer.hpp"

#include <array>
#include <functional>
#include <memory>
#include <vector>

namespace accumcl {

// Where a pass's triangles come from: mesh `mesh` at pass `view`, appended
// to `out` in submission order. The default is vertex_stage_mesh; tests give
// triangles of their own.
using MeshTriangleSource = std::function<void(int mesh, const PassView& view,
                                              std::vector<ScreenTriangle>& out,
                                              PipelineStats& stats)>;

// What the renderer needs to know of a 3D scene besides its triangles.
struct MeshSceneInfo {
  int meshes = 0;
  std::vector<bool> moving;  // per mesh: its pose changes with time
  bool camera_moves = false;
  std::vector<const Texture*> textures;  // the table ScreenTriangle::texture indexes
  // Per mesh and pass: a box (frame pixels) holding every sample inside the
  // frame that the mesh can cover (mesh_screen_bounds by default); null, or
  // a spatial pattern reaching half a pixel or more (samples outside the
  // frame): the box of the pass's triangles (a triangle source run per
  // moving mesh and pass).
  std::function<Box(int mesh, const PassView& view)> bounds;
};

// The MeshSceneInfo of a 3D scene (its world's meshes, camera and textures).
MeshSceneInfo mesh_scene_info(const Scene& scene);
// vertex_stage_mesh of the scene's world.
MeshTriangleSource vertex_stage_source(const Scene& scene);

// Every triangle draws through this: the C++ reference of one pass (the
// rasterizer's arithmetic, kernels/mesh_raster.h, over every triangle of the
// pass, with no bins): pixel colours RGBA, region-sized, row-major.
// Triangles that setup drops (zero area, coordinates beyond +-2^29 / 256 px)
// are left out, as the renderer leaves them out.
std::vector<std::array<float, 4>> mesh_reference_pass(
    const std::vector<ScreenTriangle>& triangles, const std::vector<const Texture*>& textures,
    const std::vector<SpatialSample>& pattern, const std::array<float, 3>& background,
    const Rect& region);

// Per sample (X, Y) (1/256 px), how many of `triangles` cover it by the fill
// rule (kernels/mesh_raster.h's mr_inside after setup): 1 everywhere inside
// a closed mesh, shared edges and vertices included.
std::vector<int> mesh_sample_hits(const std::vector<ScreenTriangle>& triangles,
                                  const std::vector<std::array<int, 2>>& samples);

class MeshRenderer final : public PassRenderer {
 public:
  // As Rasterizer's constructor. rolling_shutter: the readout time D
  // (frames): frame row y sees each pass at its time plus D((y + 1/2)/H -
  // 1/2), H the scene's height: every moving mesh (every mesh, when the
  // camera moves) goes through the triangle source once per row of the
  // region and pass, at that row's time, and each row has its own bins.
  MeshRenderer(const Device& device, const Scene& scene, const AccumConfig& config,
               MeshSceneInfo info, MeshTriangleSource source, double rolling_shutter = 0);
  ~MeshRenderer() override;

  const Scene& scene() const override { return scene_; }
  int channels() const override { return config_.channels; }
  const Rect& region() const override { return region_; }
  void set_region(const Rect& region) override;
  void set_pattern(const std::vector<SpatialSample>& pattern) override;
  // Runs the triangle source per pass and mesh (a still mesh's triangles are
  // made once and shared by every pass with the same jitter and lens offset
  // when the camera is still; those at the first pass's offset are kept,
  // with their device copy and bins, for the next call), sets them up and
  // bins them (8 x 8 px bins; one row high with a rolling shutter).
  void set_passes(std::int64_t frame, std::span<const Pass> passes) override;
  void rasterize(int pass, const cl::Buffer& color) override;
  void fused(const FusedBinding& target) override;
  TileBounds tile_bounds(std::int64_t frame, std::span<const Pass> passes) const override;
  void set_tiles(const TileBounds& bounds) override;
  TileSet still_tiles() const override;
  TileSet active_tiles() const override;
  void rasterize_tiles(int pass, const TileSet& tiles, const cl::Buffer& color) override;
  void fused_tiles(const FusedBinding& target) override;
  void accumulate_tiles(const TileSet& tiles, const cl::Buffer& accum) override;
  void take_stats(RenderStats& stats) override;

  // The vertex stage's counts over the passes set last (every pass counts
  // its triangles, shared or not), plus setup's own drops in `degenerate`.
  const PipelineStats& pipeline_stats() const { return pipeline_; }
  // Triangles made for the passes set last (shared ones once), and the bins'
  // entries: what the device holds.
  std::int64_t triangles_stored() const;
  std::int64_t bin_entries() const;
  // Host seconds of the last set_passes: the triangle source, setup, binning.
  double vertex_seconds() const { return vertex_seconds_; }
  double bin_seconds() const { return bin_seconds_; }

  static std::vector<std::string> kernel_files();
  std::string build_options() const;

 private:
  struct Impl;
  struct StillMesh;
  // set_passes' steps.
  bool shared_mesh(int k) const;
  bool reaches_row(double ymin, double ymax, int y) const;  // a triangle's rows, 1/256 px
  void append_mesh(int k, const PassView& view, int row, PipelineStats& st);
  void make_shared(int k, std::int64_t frame, const Pass& p, StillMesh& c);
  void keep_shared_prefix(std::int64_t frame, std::span<const Pass> passes);
  void add_pass(std::int64_t frame, const Pass& p, std::vector<StillMesh>& made);
  void upload_triangles();
  void rebin();
  int launch_args(cl::Kernel& k) const;
  void launch_tiles(cl::Kernel& k, int pass_or_count, const TileSet& tiles, const cl::Buffer& target);

  const Device& device_;
  const Scene& scene_;
  AccumConfig config_;
  Rect region_;
  MeshSceneInfo info_;
  MeshTriangleSource source_;
  double rolling_shutter_ = 0;
  std::unique_ptr<Impl> impl_;
  PipelineStats pipeline_;
  PipelineStats untaken_;  // since the last take_stats
  double vertex_seconds_ = 0, bin_seconds_ = 0;
};

}  // namespace accumcl
