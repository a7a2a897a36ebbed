#include "accumcl/integrator.hpp"

#include "accumcl/tile_bounds.hpp"

namespace accumcl {

PassIntegrator::PassIntegrator(Rasterizer& rasterizer, AccumTarget& target, ScheduleOf schedule,
                               bool fused, bool cull)
    : rasterizer_(rasterizer),
      target_(target),
      schedule_(std::move(schedule)),
      fused_(fused),
      cull_(cull) {}

void PassIntegrator::enqueue(std::int64_t frame) {
  const Schedule s = schedule_(frame);
  std::vector<double> weights;
  for (const Pass& p : s.passes) weights.push_back(p.weight);
  target_.check_weights(weights);
  rasterizer_.set_passes(frame, s.passes);
  std::vector<float> w;
  for (double x : weights) w.push_back(static_cast<float>(x));
  stats_.passes = static_cast<std::int64_t>(s.passes.size());
  if (cull_) {
    const TileBounds bounds =
        plan_tile_bounds(rasterizer_.scene(), frame, s.passes, rasterizer_.sample_reach());
    // Nothing to leave out: the full render's kernels, which cost no lists.
    if (!bounds.culls_nothing) return enqueue_culled(bounds, w);
  }
  enqueue_full(w);
}

void PassIntegrator::enqueue_full(const std::vector<float>& weights) {
  const Scene& scene = rasterizer_.scene();
  stats_.pixel_passes = std::int64_t(scene.width) * scene.height * stats_.passes;
  if (fused_) return rasterizer_.fused(target_.fused_binding());
  target_.begin_frame();
  for (int i = 0; i < rasterizer_.num_passes(); ++i) {
    rasterizer_.rasterize(i, target_.color_buffer());
    target_.add_pass(i, weights[static_cast<std::size_t>(i)]);
  }
  target_.end_frame();
}

void PassIntegrator::enqueue_culled(const TileBounds& bounds, const std::vector<float>& weights) {
  const Scene& scene = rasterizer_.scene();
  std::int64_t still_pixels = 0, active_pixels = 0;
  for (std::int32_t k : bounds.still_tiles) still_pixels += bounds.pixels(k, scene.width, scene.height);
  for (std::int32_t k : bounds.active_tiles) active_pixels += bounds.pixels(k, scene.width, scene.height);
  stats_.pixel_passes = still_pixels + active_pixels * stats_.passes;
  rasterizer_.set_tiles(bounds);
  if (fused_) return rasterizer_.fused_tiles(target_.fused_binding());
  const TileSet still = rasterizer_.still_tiles(), active = rasterizer_.active_tiles();
  target_.begin_frame();
  // Still tiles: one rasterization (any pass's: only still objects reach
  // them), then every pass's ACCUM of that colour in pass order.
  if (still.count > 0) {
    rasterizer_.rasterize_tiles(0, still, target_.color_buffer());
    target_.add_still_tiles(weights, still);
  }
  if (active.count > 0)
    for (int i = 0; i < rasterizer_.num_passes(); ++i) {
      rasterizer_.rasterize_tiles(i, active, target_.color_buffer());
      target_.add_pass_tiles(i, weights[static_cast<std::size_t>(i)], active);
    }
  target_.end_frame();
}

}  // namespace accumcl
