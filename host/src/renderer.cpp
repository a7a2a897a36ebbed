#include "accumcl/renderer.hpp"

#include "accumcl/error.hpp"

#include <cmath>
#include <string>

namespace accumcl {
namespace {

AccumConfig make_config(const Scene& scene, const RenderOptions& o) {
  AccumConfig c = o.accum;
  c.width = scene.width;
  c.height = scene.height;
  if (c.channels == 0) c.channels = scene.channels;
  if (c.channels < 1 || c.channels > 4) throw InputError("--channels must be 1 to 4");
  return c;
}

std::shared_ptr<const Filter> spatial_of(const RenderOptions& o) {
  return o.spatial ? o.spatial : parse_filter(kDefaultSpatialFilter);
}

// Every device buffer must fit the device's largest allocation, and all of
// them its memory.
void check_fits(const Device& device, const AccumConfig& c) {
  const auto elements = static_cast<std::uint64_t>(c.width) * c.height * c.channels;
  const std::uint64_t color = elements * (c.color == ColorFormat::Unorm8 ? 1 : 4);
  const std::uint64_t acc = elements * accum_bytes_per_element(c.accum);
  const DeviceInfo& d = device.info();
  const std::uint64_t largest = std::max(color, acc);
  auto mib = [](std::uint64_t b) { return std::to_string((b + (1 << 20) - 1) >> 20) + " MiB"; };
  if ((d.max_alloc && largest > d.max_alloc) || (d.global_mem && color + acc > d.global_mem / 2))
    throw InputError("scene " + std::to_string(c.width) + "x" + std::to_string(c.height) +
                     " is too large for the device: its buffers need " + mib(color + acc) +
                     " (one of " + mib(largest) + "); " + d.name + " allows " +
                     mib(d.max_alloc) + " per buffer, " + mib(d.global_mem / 2) + " in all");
}

}  // namespace

Hardware parse_hardware(std::string_view s) {
  if (s == "accum") return {};
  if (s.rfind("tbuffer:", 0) == 0) return {Hardware::Kind::TBuffer, parse_tbuffer_samples(s.substr(8))};
  if (s == "tbuffer") throw InputError("--hardware tbuffer needs its size: tbuffer:2|4|8");
  throw InputError("--hardware " + std::string(s) +
                   ": expected accum, tbuffer:2, tbuffer:4 or tbuffer:8");
}

std::string to_string(const Hardware& h) {
  return h.kind == Hardware::Kind::Accum ? "accum" : "tbuffer:" + std::to_string(h.buffers);
}

Renderer::Renderer(const Device& device, Scene scene, RenderOptions options)
    : device_(device),
      options_(std::move(options)),
      config_(make_config(scene, options_)),
      pattern_(make_spatial_pattern(options_.schedule.joint ? nullptr : spatial_of(options_).get(),
                                    options_.schedule.joint ? 1 : options_.spatial_samples)),
      rasterizer_((check_fits(device, config_), device), scene, config_) {
  if (!options_.filter) options_.filter = parse_filter("comb");
  options_.schedule.spatial = spatial_of(options_);
  rasterizer_.set_pattern(pattern_);
  if (options_.hardware.kind == Hardware::Kind::TBuffer)
    tbuffer_ = std::make_unique<TBuffer>(device, config_, options_.hardware.buffers);
  else
    accum_ = std::make_unique<AccumBuffer>(device, config_);
}

Renderer::~Renderer() = default;

Schedule Renderer::schedule(std::int64_t frame) const {
  return make_schedule(*options_.filter, options_.schedule, frame);
}

void Renderer::enqueue(std::int64_t frame, Path path) {
  const Schedule s = schedule(frame);
  if (tbuffer_) {
    std::vector<double> weights;
    for (const Pass& p : s.passes) weights.push_back(p.weight);
    check_tbuffer_schedule(weights, tbuffer_->samples());
  }
  rasterizer_.set_passes(frame, s.passes);
  last_passes_ = static_cast<std::int64_t>(s.passes.size());
  switch (path) {
    case Path::MultiPass:
      if (tbuffer_) {
        for (int i = 0; i < rasterizer_.num_passes(); ++i) {
          rasterizer_.rasterize(i, tbuffer_->color_buffer());
          tbuffer_->commit(i);
        }
        tbuffer_->scanout();
        break;
      }
      accum_->clear(0.0f);
      for (int i = 0; i < rasterizer_.num_passes(); ++i) {
        rasterizer_.rasterize(i, accum_->color_buffer());
        accum_->accum(static_cast<float>(s.passes[static_cast<std::size_t>(i)].weight));
      }
      accum_->ret(1.0f);
      break;
    case Path::Fused:
      if (tbuffer_)
        rasterizer_.fused_tbuffer(tbuffer_->color_buffer());
      else
        rasterizer_.fused(accum_->accum_buffer(), accum_->color_buffer(),
                          accum_return_scale(config_.accum, 1.0f));
      break;
    case Path::RasterOnly:
      if (!raster_only_out_) {
        const std::size_t bytes = static_cast<std::size_t>(config_.width) * config_.height *
                                  config_.channels * sizeof(float);
        try {
          raster_only_out_ =
              std::make_unique<cl::Buffer>(device_.context(), CL_MEM_READ_WRITE, bytes);
        } catch (const cl::Error& e) {
          rethrow_cl(e);
        }
      }
      rasterizer_.rasterize_only(*raster_only_out_);
      break;
  }
}

void Renderer::finish() const {
  try {
    device_.queue().finish();
  } catch (const cl::Error& e) {
    rethrow_cl(e);
  }
}

Image Renderer::render(std::int64_t frame) {
  enqueue(frame, options_.fused ? Path::Fused : Path::MultiPass);
  return tbuffer_ ? tbuffer_->download_color() : accum_->download_color();
}

}  // namespace accumcl
