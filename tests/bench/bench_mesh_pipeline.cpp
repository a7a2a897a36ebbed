// The triangle pipeline's host stage (vertex_stage) on the issue's
// benchmark mesh: a lit sphere of 100 000 triangles filling a 1024 x 768
// frame, one pass per iteration (each pass with its own time, jitter and
// lens offset, as a 16-pass frame has). Prints triangles per second.
#include "accumcl/mesh_pipeline.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <numbers>

namespace accumcl {
namespace {

// A UV sphere of radius 1: `stacks` bands of `slices` quads, each two
// triangles (one at the poles): 2 * slices * (stacks - 1) triangles.
std::shared_ptr<MeshData> sphere(int stacks, int slices) {
  auto d = std::make_shared<MeshData>();
  const double pi = std::numbers::pi;
  for (int i = 0; i <= stacks; ++i) {
    const double th = pi * i / stacks;
    for (int j = 0; j < slices; ++j) {
      const double ph = 2 * pi * j / slices;
      const std::array<float, 3> p{float(std::sin(th) * std::cos(ph)), float(std::cos(th)),
                                   float(std::sin(th) * std::sin(ph))};
      d->positions.push_back(p);
      d->normals.push_back(p);
    }
  }
  auto at = [&](int i, int j) { return static_cast<std::uint32_t>(i * slices + (j % slices)); };
  for (int i = 0; i < stacks; ++i)
    for (int j = 0; j < slices; ++j) {
      // Counter-clockwise seen from outside.
      if (i > 0) d->triangles.push_back({at(i, j), at(i, j + 1), at(i + 1, j)});
      if (i + 1 < stacks) d->triangles.push_back({at(i, j + 1), at(i + 1, j + 1), at(i + 1, j)});
    }
  return d;
}

World sphere_world(bool lit, int lights, FaceCull cull = FaceCull::Back) {
  World w;
  w.camera.yfov = 45;
  w.camera.near = 1;
  w.camera.far = 10;
  w.camera.position = {0, 0, 3};
  w.camera.target = {0, 0, 0};
  w.camera.aperture = 0.05;
  w.camera.focus = 3;
  for (int k = 0; k < lights; ++k) {
    Light l;
    l.position = k == 0 ? Vec4{0, 3, 3, 0} : Vec4{-2, 1, 2, 1};
    l.linear_attenuation = k == 0 ? 0 : 0.1;
    w.lights.push_back(l);
  }
  MeshObject m;
  m.name = "sphere";
  m.cull = cull;
  m.motion.angular_velocity = 0.01;
  Primitive p;
  p.data = sphere(201, 250);
  p.lit = lit;
  p.material.specular = {0.7, 0.7, 0.7};
  p.material.shininess = 40;
  m.primitives.push_back(p);
  w.meshes.push_back(m);
  return w;
}

void run_passes(benchmark::State& state, const World& w) {
  std::vector<ScreenTriangle> out;
  PipelineStats stats;
  int pass = 0;
  for (auto _ : state) {
    PassView v;
    v.time = pass / 16.0;
    v.dx = ((pass * 5) % 16) / 16.0 - 0.5;
    v.dy = ((pass * 11) % 16) / 16.0 - 0.5;
    v.lu = 0.3 * std::cos(pass);
    v.lv = 0.3 * std::sin(pass);
    ++pass;
    out.clear();
    stats = {};
    vertex_stage(w, 1024, 768, v, out, stats);
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["triangles"] = static_cast<double>(stats.submitted);
  state.counters["drawn"] = static_cast<double>(stats.drawn);
  state.counters["culled"] = static_cast<double>(stats.culled);
  state.counters["tri/s"] =
      benchmark::Counter(static_cast<double>(stats.submitted), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_VertexStageUnlit(benchmark::State& state) { run_passes(state, sphere_world(false, 0)); }
void BM_VertexStageLitOneLight(benchmark::State& state) { run_passes(state, sphere_world(true, 1)); }
void BM_VertexStageLitTwoLights(benchmark::State& state) { run_passes(state, sphere_world(true, 2)); }
// Nothing culled: every triangle facing the camera or not is lit and emitted.
void BM_VertexStageLitOneLightNoCull(benchmark::State& state) {
  run_passes(state, sphere_world(true, 1, FaceCull::None));
}

BENCHMARK(BM_VertexStageUnlit)->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK(BM_VertexStageLitOneLight)->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK(BM_VertexStageLitTwoLights)->Unit(benchmark::kMillisecond)->MinTime(0.5);
BENCHMARK(BM_VertexStageLitOneLightNoCull)->Unit(benchmark::kMillisecond)->MinTime(0.5);

}  // namespace
}  // namespace accumcl

BENCHMARK_MAIN();
