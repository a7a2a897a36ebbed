#include "accumcl/integrator.hpp"

namespace accumcl {

PassIntegrator::PassIntegrator(Rasterizer& rasterizer, AccumTarget& target, ScheduleOf schedule,
                               bool fused)
    : rasterizer_(rasterizer), target_(target), schedule_(std::move(schedule)), fused_(fused) {}

void PassIntegrator::enqueue(std::int64_t frame) {
  const Schedule s = schedule_(frame);
  std::vector<double> weights;
  for (const Pass& p : s.passes) weights.push_back(p.weight);
  target_.check_weights(weights);
  rasterizer_.set_passes(frame, s.passes);
  stats_.passes = static_cast<std::int64_t>(s.passes.size());
  if (fused_) {
    rasterizer_.fused(target_.fused_binding());
    return;
  }
  target_.begin_frame();
  for (int i = 0; i < rasterizer_.num_passes(); ++i) {
    rasterizer_.rasterize(i, target_.color_buffer());
    target_.add_pass(i, static_cast<float>(weights[static_cast<std::size_t>(i)]));
  }
  target_.end_frame();
}

}  // namespace accumcl
