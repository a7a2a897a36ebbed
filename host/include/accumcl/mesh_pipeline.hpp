// The triangle pipeline's host stage (docs/render.md, "The pass"): for one
// pass of a 3D scene, every mesh's triangles transformed at the pass's time
// with its jittered projection and lens offset, lit per vertex by OpenGL's
// fixed-function equation, culled, clipped and mapped to the window, all in
// double and rounded once into ScreenTriangles, which the rasterizer
// (kernels/mesh_raster.cl and its C++ reference) draws. Pure maths: no
// OpenCL here.
#pragma once

#include "accumcl/objects/object.hpp"
#include "accumcl/rect.hpp"
#include "accumcl/world.hpp"

#include <array>
#include <cstdint>
#include <limits>
#include <vector>

namespace accumcl {

// Window positions are fixed point: 1/256 px (GL_SUBPIXEL_BITS 8, as
// llvmpipe), origin at the frame's top-left corner, x right, y down; pixel
// (px, py)'s centre is ((px + 1/2) * 256, (py + 1/2) * 256). Triangles are
// clipped to a guard band so that |x|, |y| <= 2^28 (2^20 px): a difference
// of two coordinates fits an int32 and an edge function's products an int64.
inline constexpr int kSubpixelBits = 8;
inline constexpr int kSubpixelOne = 1 << kSubpixelBits;

// What one pass looks like: time, sub-pixel jitter and lens offset (Pass).
struct PassView {
  double time = 0;       // absolute frames (frame + Pass::t)
  double dx = 0, dy = 0;  // the sample point moves dx px right, dy px down
  double lu = 0, lv = 0;  // lens offset on the unit disk
  // How far (px) outside the frame the pass's samples reach: they lie in
  // [-reach, width + reach] x [-reach, height + reach] (for a spatial
  // pattern, its largest offset from the pixel centre less 1/2). Triangles
  // wholly beyond that are dropped; infinite: none is dropped for lying off
  // the frame, only past the guard band (below).
  double reach = std::numeric_limits<double>::infinity();
};

// The projection of pass `view` for a width x height frame: gluPerspective /
// glOrtho (or the glTF camera's), the window shifted as accPerspective does
// for (dx, dy) and sheared as accFrustum does for the lens.
Mat4 pass_projection(const Camera& camera, int width, int height, const PassView& view);
// World to eye for the pass: the camera's view at the pass's time with the
// eye moved by (lu, lv) * aperture.
Mat4 pass_view(const Camera& camera, const PassView& view);

struct ScreenVertex {
  std::int32_t x = 0, y = 0;  // window, 1/256 px
  float z = 0;                // window depth in [0, 1] (glDepthRange(0, 1))
  float inv_w = 1;            // 1 / w_clip (perspective-correct interpolation)
  std::array<float, 4> color{0, 0, 0, 1};  // lit or unlit colour, clamped to [0, 1]
  std::array<float, 2> uv{0, 0};
};

// A triangle as the rasterizer draws it, in submission order (which decides
// depth ties: the first drawn wins under GL_LESS). Flat shading has put the
// provoking (last) vertex's colour on all three. The vertices keep the
// submitted order, so either winding reaches the rasterizer (the cull test
// is done); its snapped area is never zero.
struct ScreenTriangle {
  std::array<ScreenVertex, 3> v;
  std::int32_t texture = -1;  // index into the pass's texture table; -1: none
  std::int32_t mesh = 0;      // World::meshes index
};

struct PipelineStats {
  std::int64_t submitted = 0;   // triangles in
  std::int64_t culled = 0;      // by cull / front_face
  std::int64_t clipped = 0;     // wholly outside the view volume
  std::int64_t degenerate = 0;  // zero area after snapping, or non-finite
  std::int64_t drawn = 0;       // triangles out (a clipped one may give several)
};

// Every mesh's triangles for one pass (meshes in scene order, primitives and
// triangles in file order), appended to `out`. `textures` names each
// primitive's texture by its index in the order first met (the rasterizer's
// table).
void vertex_stage(const World& world, int width, int height, const PassView& view,
                  std::vector<ScreenTriangle>& out, PipelineStats& stats);
// One mesh only (for reuse of a still mesh's triangles across passes).
void vertex_stage_mesh(const World& world, int mesh, int width, int height, const PassView& view,
                       std::vector<ScreenTriangle>& out, PipelineStats& stats);

// The table of textures vertex_stage's indices refer to.
std::vector<const Texture*> texture_table(const World& world);

// A box (frame pixels) holding every point that mesh `mesh` can cover at
// pass `view`: window points (px, x right, y down) within [x0, x1] x
// [y0, y1] (not cut to the frame); unbounded when some corner of a
// primitive's bounding box lies behind the near plane (or past the guard
// band); empty (x0 > x1) when the mesh lies wholly beyond the frame by
// more than view.reach. Samples' offsets from the pixel centres are the
// caller's to add.
Box mesh_screen_bounds(const World& world, int mesh, int width, int height, const PassView& view);

}  // namespace accumcl
