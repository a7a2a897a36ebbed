// 3D scenes: accumcl against Mesa's llvmpipe, both sides in one run
// (docs/performance.md, "3D: accumcl against llvmpipe"; the scenes come from
// tests/bench/mesh_vs_llvmpipe.sh). For each scene file: accumcl's Renderer
// (in this process, --color unorm8 --accum snorm16, one spatial sample at the
// pixel centre, N passes of the box shutter; multi-pass and --fused) renders
// frames 1..K after a warm-up frame 0; llvmpipe through OSMesa draws the same passes of the same
// frames (tests/mesa_world.cpp: display lists, glAccum) after its own
// warm-up. Prints the median ms per frame of each, triangles per second
// (triangles x passes / s), samples per second (pixels x passes / s), the
// ratio, and how closely the two frames agree.
//
//   mesh_vs_llvmpipe SCENE.json [--passes N] [--frames K]
// (not a Google Benchmark program: run_benchmarks.sh leaves it out).
#include "accumcl/accum_buffer.hpp"
#include "accumcl/error.hpp"
#include "accumcl/filter.hpp"
#include "accumcl/renderer.hpp"
#include "accumcl/scene.hpp"
#include "mesa_world.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

namespace {

using namespace accumcl;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int run(const std::string& path, int passes, int frames) {
  std::string why;
  if (!testing::mesa_available(&why)) {
    std::fprintf(stderr, "mesh_vs_llvmpipe: no llvmpipe through OSMesa: %s\n", why.c_str());
    return 77;
  }
  const Scene scene = load_scene(path);
  if (!scene.is_3d()) {
    std::fprintf(stderr, "mesh_vs_llvmpipe: %s: not a 3D scene (no \"camera\")\n", path.c_str());
    return 2;
  }
  RenderOptions o;
  o.filter = parse_filter("box");
  o.schedule.samples = passes;
  o.schedule.spatial = parse_filter("box:width=1");
  o.spatial_samples = 1;
  o.accum = AccumConfig{0, 0, 0, ColorFormat::Unorm8, AccumFormat::Snorm16, Overflow::Wrap};
  static Device device = Device::open();
  const World& world = *scene.world;
  const int w = scene.width, h = scene.height;
  const double tris = static_cast<double>(world.triangles());

  // accumcl's two ways through the passes: multi-pass (the default) and
  // --fused, each timed over frames 1..K after its own warm-up frame.
  struct Side {
    const char* name = "";
    double seconds = 0;
    Image last;
  };
  std::vector<Side> sides(2);
  sides[0].name = "multi-pass";
  sides[1].name = "--fused";
  std::unique_ptr<Renderer> first;
  for (std::size_t k = 0; k < sides.size(); ++k) {
    RenderOptions ok = o;
    ok.fused = k == 1;
    auto r = std::make_unique<Renderer>(device, scene, ok);
    if (r->rasterizer() != nullptr) {
      std::fprintf(stderr, "mesh_vs_llvmpipe: this build draws 3D scenes with the 2D rasterizer (no triangle pipeline)\n");
      return 77;
    }
    std::vector<double> times;
    for (int f = 0; f <= frames; ++f) {
      const auto t0 = std::chrono::steady_clock::now();
      Image im = r->render(f);
      const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (f > 0) times.push_back(sec);
      sides[k].last = std::move(im);
    }
    sides[k].seconds = median(times);
    if (!first) first = std::move(r);
  }
  Renderer& r = *first;
  const Image& last = sides[0].last;
  std::vector<double> theirs;
  testing::MesaSession mesa(w, h);
  testing::MesaFrame mf;
  for (int f = 0; f <= frames; ++f) {
    std::vector<testing::MesaPass> ps;
    for (const Pass& p : r.schedule(f).passes)
      ps.push_back({static_cast<double>(f) + p.t, p.weight, p.dx, p.dy, p.lu, p.lv});
    mf = mesa.render(world, scene.background, ps);
    if (f > 0) theirs.push_back(mesa.last_render_seconds());
  }
  // The last frame of both: how closely they agree.
  std::int64_t same = 0, within1 = 0;
  int maxd = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      int d = 0;
      for (int c = 0; c < 3; ++c) {
        const int g = unorm8_from_float(last.at(x, y, last.channels == 1 ? 0 : c));
        d = std::max(d, std::abs(g - int(mf.at(x, y, c))));
      }
      same += d == 0;
      within1 += d <= 1;
      maxd = std::max(maxd, d);
    }
  const double m = median(theirs);
  const double samples = static_cast<double>(w) * h * passes;
  std::printf("%s: %dx%d, %d passes, %.0f triangles\n", path.c_str(), w, h, passes, tris);
  for (const Side& sd : sides)
    std::printf("  accumcl %-11s %8.1f ms/frame  %7.2f Mtri/s  %7.1f Msamples/s  (llvmpipe / accumcl %.2fx)\n", sd.name,
                sd.seconds * 1e3, tris * passes / sd.seconds / 1e6, samples / sd.seconds / 1e6, m / sd.seconds);
  std::printf("  llvmpipe glAccum    %8.1f ms/frame  %7.2f Mtri/s  %7.1f Msamples/s\n", m * 1e3,
              tris * passes / m / 1e6, samples / m / 1e6);
  std::printf("  (medians of %d frames each after a warm-up frame; %s)\n", frames, device.info().name.c_str());
  std::printf("  last frame, multi-pass against llvmpipe: %.4f %% of pixels identical, %.4f %% within 1 level, max diff %d\n",
              100.0 * same / (double(w) * h), 100.0 * within1 / (double(w) * h), maxd);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  std::string path;
  int passes = 16, frames = 3;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if ((a == "--passes" || a == "--frames") && i + 1 < argc) {
      const int v = std::atoi(argv[++i]);
      if (v < 1 || v > 4096) {
        std::fprintf(stderr, "mesh_vs_llvmpipe: %s: expected 1 to 4096\n", a.c_str());
        return 2;
      }
      (a == "--passes" ? passes : frames) = v;
    } else if (path.empty() && a.rfind("--", 0) != 0) {
      path = a;
    } else {
      std::fprintf(stderr, "usage: mesh_vs_llvmpipe SCENE.json [--passes N] [--frames K]\n");
      return 2;
    }
  }
  if (path.empty()) {
    std::fprintf(stderr, "usage: mesh_vs_llvmpipe SCENE.json [--passes N] [--frames K]\n");
    return 2;
  }
  try {
    return run(path, passes, frames);
  } catch (const InputError& e) {
    std::fprintf(stderr, "mesh_vs_llvmpipe: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mesh_vs_llvmpipe: %s\n", e.what());
    return 1;
  }
}
