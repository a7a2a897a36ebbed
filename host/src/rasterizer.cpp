#include "accumcl/rasterizer.hpp"

#include "accumcl/error.hpp"
#include "accumcl/sobol.hpp"

#include <cmath>
#include <algorithm>
#include <cstring>
#include <numbers>
#include <stdexcept>

namespace accumcl {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

double sign_of(double v) { return v < 0 ? -1.0 : 1.0; }

// Integer offsets travel in float slots as their bit patterns (as_int in the kernel).
float int_bits(std::int32_t v) {
  float f;
  std::memcpy(&f, &v, sizeof f);
  return f;
}

double frac(double v) { return v - std::floor(v); }

template <typename T>
cl::Buffer upload(const Device& device, const std::vector<T>& data) {
  // Never an empty buffer: OpenCL refuses size 0.
  const std::size_t bytes = std::max<std::size_t>(data.size() * sizeof(T), 16);
  cl::Buffer b(device.context(), CL_MEM_READ_ONLY, bytes);
  if (!data.empty())
    device.queue().enqueueWriteBuffer(b, CL_TRUE, 0, data.size() * sizeof(T), data.data());
  return b;
}

}  // namespace

std::vector<SpatialSample> make_spatial_pattern(const Filter* filter, int samples) {
  if (samples < 1) throw InputError("--spatial-samples must be at least 1");
  if (filter == nullptr || filter->is_comb()) return {{0.0, 0.0, 1.0}};
  std::vector<SpatialSample> out;
  out.reserve(static_cast<std::size_t>(samples));
  double sum = 0;
  const double s = static_cast<double>(samples);
  for (int i = 0; i < samples; ++i) {
    const double ux = (i + 0.5) / s;
    // Sobol' dimension 0 is the base-2 radical inverse (van der Corput):
    // with (i + 0.5)/S on x, the Hammersley (0,2)-net.
    const double uy = sobol_bits(static_cast<std::uint32_t>(i), 0) * 0x1p-32 + 0.5 / s;
    SpatialSample p;
    p.dx = filter->inverse_abs_cdf(ux);
    p.dy = filter->inverse_abs_cdf(uy);
    p.weight = sign_of(filter->evaluate(p.dx)) * sign_of(filter->evaluate(p.dy));
    sum += p.weight;
    out.push_back(p);
  }
  if (!(std::fabs(sum) > 0.5))
    throw InputError("the spatial filter's signed samples cancel; use more --spatial-samples");
  for (SpatialSample& p : out) p.weight /= sum;
  return out;
}

std::vector<float> pack_objects(const Scene& scene, double time) {
  std::vector<float> rec(scene.objects.size() * kRecordFloats, 0.0f);
  std::int32_t point_offset = 0;
  std::int32_t texel_offset = 0;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& o = scene.objects[i];
    float* r = rec.data() + i * kRecordFloats;
    r[0] = static_cast<float>(static_cast<int>(o.type));
    for (int k = 0; k < 3; ++k) r[1 + k] = o.color[static_cast<std::size_t>(k)];
    const Vec2 p = o.position_at(time);
    const double a = o.angle_at(time);
    const double ca = std::cos(kTwoPi * a), sa = std::sin(kTwoPi * a);
    switch (o.type) {
      case ObjectType::Fence: {
        r[4] = static_cast<float>(ca);
        r[5] = static_cast<float>(sa);
        double phase = std::fmod(p.x * ca + p.y * sa, o.period);
        if (phase < 0) phase += o.period;
        r[6] = static_cast<float>(phase);
        r[7] = static_cast<float>(o.period);
        r[8] = static_cast<float>(o.duty * o.period);
        r[9] = static_cast<float>(1.0 / o.period);
        break;
      }
      case ObjectType::Star:
      case ObjectType::Wheel:
        r[4] = static_cast<float>(p.x);
        r[5] = static_cast<float>(p.y);
        r[6] = static_cast<float>(frac(a));
        if (o.type == ObjectType::Star) {
          r[7] = static_cast<float>(o.radius * o.radius);
          r[8] = static_cast<float>(o.spokes);
        } else {
          r[7] = static_cast<float>(o.radius);
          r[8] = static_cast<float>(o.spokes);
          r[9] = static_cast<float>(0.5 * o.spoke_width);
          r[10] = static_cast<float>(o.radius - o.rim_width);
          r[11] = static_cast<float>(o.hub_radius);
        }
        break;
      case ObjectType::Polygon: {
        r[4] = static_cast<float>(p.x);
        r[5] = static_cast<float>(p.y);
        r[6] = static_cast<float>(ca);
        r[7] = static_cast<float>(sa);
        r[8] = int_bits(point_offset);
        r[9] = static_cast<float>(o.points.size());
        double x0 = 1e300, y0 = 1e300, x1 = -1e300, y1 = -1e300;
        for (const Vec2& q : o.points) {
          x0 = std::min(x0, q.x), y0 = std::min(y0, q.y);
          x1 = std::max(x1, q.x), y1 = std::max(y1, q.y);
        }
        r[10] = std::nextafter(static_cast<float>(x0), -INFINITY);
        r[11] = std::nextafter(static_cast<float>(y0), -INFINITY);
        r[12] = std::nextafter(static_cast<float>(x1), INFINITY);
        r[13] = std::nextafter(static_cast<float>(y1), INFINITY);
        point_offset += static_cast<std::int32_t>(o.points.size());
        break;
      }
      case ObjectType::Image:
        r[4] = static_cast<float>(p.x);
        r[5] = static_cast<float>(p.y);
        r[6] = static_cast<float>(ca);
        r[7] = static_cast<float>(sa);
        r[8] = static_cast<float>(o.image.width);
        r[9] = static_cast<float>(o.image.height);
        r[10] = int_bits(texel_offset);
        r[11] = static_cast<float>(o.image.channels);
        texel_offset += static_cast<std::int32_t>(o.image.pixels.size());
        break;
    }
  }
  return rec;
}

Rasterizer::Rasterizer(const Device& device, const Scene& scene, const AccumConfig& config)
    : device_(device), scene_(scene), config_(config) {
  if (config.channels < 1 || config.channels > 4) throw InputError("channels must be 1 to 4");
  if (config.width != scene.width || config.height != scene.height)
    throw std::invalid_argument("Rasterizer: the buffer size differs from the scene's");
  try {
    program_ = device.program({"accum_ops.cl", "raster.cl"}, build_options());
    raster_ = cl::Kernel(program_, "raster");
    raster_only_ = cl::Kernel(program_, "raster_only");
    fused_ = cl::Kernel(program_, "raster_fused");
    fused_tbuffer_ = cl::Kernel(program_, "raster_fused_tbuffer");
    std::vector<cl_float2> pts;
    std::vector<float> tex;
    for (const SceneObject& o : scene_.objects) {
      for (const Vec2& q : o.points)
        pts.push_back(cl_float2{{static_cast<float>(q.x), static_cast<float>(q.y)}});
      tex.insert(tex.end(), o.image.pixels.begin(), o.image.pixels.end());
    }
    points_ = upload(device, pts);
    texels_ = upload(device, tex);
  } catch (const cl::Error& e) {
    rethrow_cl(e);
  }
  set_pattern({{0.0, 0.0, 1.0}});
}

std::string Rasterizer::build_options() const {
  return accum_build_options(config_) + " -DCHANNELS=" + std::to_string(config_.channels);
}

void Rasterizer::set_pattern(const std::vector<SpatialSample>& pattern) {
  std::vector<cl_float4> p;
  for (const SpatialSample& s : pattern)
    p.push_back(cl_float4{{static_cast<float>(s.dx), static_cast<float>(s.dy),
                           static_cast<float>(s.weight), 0.0f}});
  try {
    pattern_ = upload(device_, p);
  } catch (const cl::Error& e) {
    rethrow_cl(e);
  }
  pattern_size_ = static_cast<int>(pattern.size());
}

void Rasterizer::set_passes(std::int64_t frame, const std::vector<Pass>& passes) {
  std::vector<float> records;
  records.reserve(passes.size() * scene_.objects.size() * kRecordFloats);
  std::vector<cl_float4> offsets;
  for (const Pass& p : passes) {
    const std::vector<float> r = pack_objects(scene_, static_cast<double>(frame) + p.t);
    records.insert(records.end(), r.begin(), r.end());
    offsets.push_back(cl_float4{{static_cast<float>(p.dx), static_cast<float>(p.dy),
                                 static_cast<float>(p.weight), 0.0f}});
  }
  try {
    const std::size_t rbytes = std::max<std::size_t>(records.size() * sizeof(float), 16);
    if (rbytes > records_capacity_) {
      records_ = cl::Buffer(device_.context(), CL_MEM_READ_ONLY, rbytes);
      records_capacity_ = rbytes;
    }
    const std::size_t obytes = std::max<std::size_t>(offsets.size() * sizeof(cl_float4), 16);
    if (obytes > offsets_capacity_) {
      pass_offsets_ = cl::Buffer(device_.context(), CL_MEM_READ_ONLY, obytes);
      offsets_capacity_ = obytes;
    }
    const cl::CommandQueue& q = device_.queue();
    if (!records.empty())
      q.enqueueWriteBuffer(records_, CL_TRUE, 0, records.size() * sizeof(float), records.data());
    if (!offsets.empty())
      q.enqueueWriteBuffer(pass_offsets_, CL_TRUE, 0, offsets.size() * sizeof(cl_float4),
                           offsets.data());
  } catch (const cl::Error& e) {
    rethrow_cl(e);
  }
  num_passes_ = static_cast<int>(passes.size());
}

int Rasterizer::set_scene_args(cl::Kernel& kernel, int pass_or_count) const {
  const cl_float4 bg{{scene_.background[0], scene_.background[1], scene_.background[2], 1.0f}};
  kernel.setArg(0, records_);
  kernel.setArg(1, static_cast<cl_int>(scene_.objects.size()));
  kernel.setArg(2, static_cast<cl_int>(pass_or_count));
  kernel.setArg(3, pass_offsets_);
  kernel.setArg(4, pattern_);
  kernel.setArg(5, static_cast<cl_int>(pattern_size_));
  kernel.setArg(6, points_);
  kernel.setArg(7, texels_);
  kernel.setArg(8, bg);
  kernel.setArg(9, static_cast<cl_int>(scene_.width));
  kernel.setArg(10, static_cast<cl_int>(scene_.height));
  return 11;
}

namespace {
cl::NDRange global_range(const Scene& s) {
  return cl::NDRange(static_cast<std::size_t>(s.width), static_cast<std::size_t>(s.height));
}
}  // namespace

void Rasterizer::rasterize(int pass, const cl::Buffer& color) {
  if (pass < 0 || pass >= num_passes_) throw std::out_of_range("Rasterizer::rasterize: pass");
  try {
    const int next = set_scene_args(raster_, pass);
    raster_.setArg(next, color);
    device_.queue().enqueueNDRangeKernel(raster_, cl::NullRange, global_range(scene_));
  } catch (const cl::Error& e) {
    rethrow_cl(e);
  }
}

void Rasterizer::rasterize_only(const cl::Buffer& out) {
  try {
    const int next = set_scene_args(raster_only_, num_passes_);
    raster_only_.setArg(next, out);
    device_.queue().enqueueNDRangeKernel(raster_only_, cl::NullRange, global_range(scene_));
  } catch (const cl::Error& e) {
    rethrow_cl(e);
  }
}

void Rasterizer::fused(const cl::Buffer& accum, const cl::Buffer& color, float return_scale) {
  try {
    int next = set_scene_args(fused_, num_passes_);
    fused_.setArg(next++, accum);
    fused_.setArg(next++, color);
    fused_.setArg(next, return_scale);
    device_.queue().enqueueNDRangeKernel(fused_, cl::NullRange, global_range(scene_));
  } catch (const cl::Error& e) {
    rethrow_cl(e);
  }
}

void Rasterizer::fused_tbuffer(const cl::Buffer& color) {
  try {
    const int next = set_scene_args(fused_tbuffer_, num_passes_);
    fused_tbuffer_.setArg(next, color);
    device_.queue().enqueueNDRangeKernel(fused_tbuffer_, cl::NullRange, global_range(scene_));
  } catch (const cl::Error& e) {
    rethrow_cl(e);
  }
}

}  // namespace accumcl
