// Mesa as the oracle of 3D scenes: an accumcl::World drawn by Mesa's own
// software OpenGL (llvmpipe through OSMesa) the way an accumulation-buffer
// program of the era drew it (Haeberli & Akeley 1990; the OpenGL
// Programming Guide's accFrustum / accPerspective): per pass, the jittered
// projection with glFrustum or glOrtho, the view and each mesh's placement
// with GL's own matrix calls, fixed-function lights and materials, the depth
// test, then glAccum(GL_ACCUM, weight); at the end glAccum(GL_RETURN, 1).
//
// Written independently of accumcl's vertex stage (host/src/mesh_pipeline):
// nothing here calls it; the placement comes from the mesh's keys through
// glTranslated / glRotated / glScaled (glTF node matrices and animation
// channels excepted: those use world.hpp's GltfNode).
//
// Without OSMesa (libosmesa6-dev) mesa_available() is false and the render
// functions throw.
#pragma once

#include "accumcl/image_io.hpp"
#include "accumcl/world.hpp"

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace accumcl::testing {

// One pass as accumcl's Pass and PassView mean it: t in absolute frames,
// the sample point moved dx px right and dy px down, the lens offset (lu,
// lv) on the unit disk, ACCUMed with `weight`.
struct MesaPass {
  double t = 0;
  double weight = 1;
  double dx = 0, dy = 0;
  double lu = 0, lv = 0;
};

// An 8-bit RGB frame, row 0 the top row (accumcl's convention).
struct MesaFrame {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // width * height * 3

  std::uint8_t at(int x, int y, int c) const {
    return rgb[(static_cast<std::size_t>(y) * width + x) * 3 + c];
  }
  // k / 255 per channel, `channels` 1 (red only) or 3.
  Image to_image(int channels = 3) const;
};

// True when an OSMesa context with 24 depth bits and a 16-bit accumulation
// buffer can be made (llvmpipe pinned); else false with the reason.
bool mesa_available(std::string* why = nullptr);

// The frame `passes` accumulate: glClearAccum(0), per pass glClear(colour,
// depth) to `background`, draw, glAccum(GL_ACCUM, weight); then
// glAccum(GL_RETURN, 1) and glReadPixels. Throws std::runtime_error when
// OSMesa is missing or GL reports an error.
MesaFrame mesa_render(const World& world, int width, int height, const std::array<float, 3>& background,
                      const std::vector<MesaPass>& passes);

// One pass's colour buffer as drawn, without the accumulation buffer.
MesaFrame mesa_draw_pass(const World& world, int width, int height, const std::array<float, 3>& background,
                         const MesaPass& pass);

// How many times each sample of one pass is drawn: every triangle added
// into the colour buffer with glBlendFunc(GL_ONE, GL_ONE) in the colour
// 1/255 (one 8-bit level per hit), depth test, lighting and textures off.
// The count of pixel (x, y) is at(x, y, 0).
MesaFrame mesa_coverage_count(const World& world, int width, int height, const MesaPass& pass);

// One OSMesa context of width x height kept across frames, with its
// textures and display lists (one per primitive's geometry, compiled on
// first use), as an interactive program kept them: for the benchmark and
// for tests that draw many frames. The functions above make one each call.
class MesaSession {
 public:
  MesaSession(int width, int height);  // throws std::runtime_error without OSMesa
  ~MesaSession();
  MesaSession(const MesaSession&) = delete;
  MesaSession& operator=(const MesaSession&) = delete;

  MesaFrame render(const World& world, const std::array<float, 3>& background, const std::vector<MesaPass>& passes);
  MesaFrame draw_pass(const World& world, const std::array<float, 3>& background, const MesaPass& pass);
  MesaFrame coverage_count(const World& world, const MesaPass& pass);
  // Wall-clock seconds of the last render(): passes, glAccum and the
  // read-back of the frame (display lists compiled in it included).
  double last_render_seconds() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The Red Book's 8-point jitter table (jitter.h, j8), in pixels: the
// accPerspective's pixdx, pixdy of each pass.
inline constexpr std::array<std::array<double, 2>, 8> kRedBookJitter8{{
    {-0.334818, 0.435331},
    {0.286438, -0.393495},
    {0.459462, 0.141540},
    {-0.414498, -0.192829},
    {-0.183790, 0.082102},
    {-0.079263, -0.317383},
    {0.102254, 0.299133},
    {0.164216, -0.054399},
}};

}  // namespace accumcl::testing
