#include "accumcl/rasterizer.hpp"

#include "accumcl/error.hpp"
#include "accumcl/mesh_renderer.hpp"
#include "accumcl/sobol.hpp"
#include "objects/record_layout.hpp"

#include <cmath>
#include <algorithm>
#include <cstring>
#include <numbers>
#include <stdexcept>
#include <variant>

namespace accumcl {
namespace {

double sign_of(double v) { return v < 0 ? -1.0 : 1.0; }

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

std::vector<ObjectRecord> pack_objects(const Scene& scene, double time) {
  std::vector<ObjectRecord> rec(scene.objects.size());
  RecordOffsets offsets;
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& o = scene.objects[i];
    ObjectRecord& r = rec[i];
    std::memset(&r, 0, sizeof r);
    std::visit(
        [&](const auto& shape) {
          r.type = std::decay_t<decltype(shape)>::kTypeId;
          shape.pack(o.pose_at(time), offsets, r);
        },
        o.shape);
    for (int k = 0; k < 3; ++k) r.color[k] = o.color[static_cast<std::size_t>(k)];
  }
  return rec;
}

std::vector<MotionRecord> pack_motion(const Scene& scene, double time) {
  std::vector<MotionRecord> rec(scene.objects.size());
  for (std::size_t i = 0; i < scene.objects.size(); ++i) {
    const SceneObject& o = scene.objects[i];
    const Motion& m = o.motion;
    const Vec2 p = o.position_at(time);
    rec[i] = {{static_cast<float>(m.velocity.x + m.acceleration.x * time),
               static_cast<float>(m.velocity.y + m.acceleration.y * time)},
              {static_cast<float>(m.acceleration.x), static_cast<float>(m.acceleration.y)},
              static_cast<float>(m.angular_velocity + m.angular_acceleration * time),
              static_cast<float>(m.angular_acceleration),
              {static_cast<float>(p.x), static_cast<float>(p.y)}};
  }
  return rec;
}

RecordData pack_object_data(const Scene& scene) {
  RecordData data;
  for (const SceneObject& o : scene.objects)
    std::visit([&](const auto& shape) { shape.append_data(data); }, o.shape);
  return data;
}

Rasterizer::Rasterizer(const Device& device, const Scene& scene, const AccumConfig& config,
                       double rolling_shutter)
    : device_(device), scene_(scene), config_(config), rolling_shutter_(rolling_shutter) {
  if (config.channels < 1 || config.channels > 4) throw InputError("channels must be 1 to 4");
  if (config.width < 1 || config.height < 1 || config.width > scene.width ||
      config.height > scene.height)
    throw std::invalid_argument("Rasterizer: the buffer size exceeds the scene's");
  region_ = {0, 0, config.width, config.height};
  program_ = device.program(kernel_files(), build_options());
  raster_ = cl::Kernel(program_, "raster");
  fused_ = cl::Kernel(program_, "raster_fused");
  fused_tbuffer_ = cl::Kernel(program_, "raster_fused_tbuffer");
  raster_tiles_ = cl::Kernel(program_, "raster_tiles");
  fused_tiles_ = cl::Kernel(program_, "raster_fused_tiles");
  fused_tbuffer_tiles_ = cl::Kernel(program_, "raster_fused_tbuffer_tiles");
  accum_tiles_ = cl::Kernel(program_, "raster_accum_tiles");
  const RecordData data = pack_object_data(scene_);
  points_ = device.upload(data.points);
  texels_ = device.upload(data.texels);
  std::vector<float> shift(rolling_shutter_ != 0 ? static_cast<std::size_t>(scene.height) : 4, 0.0f);
  if (rolling_shutter_ != 0)
    for (int y = 0; y < scene.height; ++y)
      shift[static_cast<std::size_t>(y)] =
          static_cast<float>(rolling_shutter_shift(rolling_shutter_, y, scene.height));
  row_shift_ = device.upload(shift);
  motion_ = cl::Buffer(device.context(), CL_MEM_READ_ONLY, 16);
  motion_capacity_ = 16;
  set_pattern({{0.0, 0.0, 1.0}});
}

TileBounds Rasterizer::tile_bounds(std::int64_t frame, std::span<const Pass> passes) const {
  return plan_tile_bounds(scene_, frame, passes, sample_reach_, region_, rolling_shutter_);
}

std::unique_ptr<PassRenderer> make_pass_renderer(const Device& device, const Scene& scene,
                                                 const AccumConfig& config, double rolling_shutter) {
  if (scene.is_3d())
    return std::make_unique<MeshRenderer>(device, scene, config, mesh_scene_info(scene),
                                          vertex_stage_source(scene), rolling_shutter);
  return std::make_unique<Rasterizer>(device, scene, config, rolling_shutter);
}

std::vector<std::string> Rasterizer::kernel_files() {
  std::vector<std::string> files{"accum_ops.cl", "raster_store.cl", "object_records.h",
                                 "object_common.cl"};
  for (const std::string& f : kernel_files_under("objects")) files.push_back(f);
  files.push_back("raster.cl");
  files.push_back("raster_refine.cl");
  return files;
}

std::string Rasterizer::build_options() const {
  return accum_build_options(config_) + " -DCHANNELS=" + std::to_string(config_.channels) +
         (rolling_shutter_ != 0 ? " -DROLLING_SHUTTER" : "");
}

void Rasterizer::set_pattern(const std::vector<SpatialSample>& pattern) {
  std::vector<cl_float4> p;
  for (const SpatialSample& s : pattern)
    p.push_back(cl_float4{{static_cast<float>(s.dx), static_cast<float>(s.dy),
                           static_cast<float>(s.weight), 0.0f}});
  pattern_ = device_.upload(p);
  pattern_size_ = static_cast<int>(pattern.size());
  sample_reach_ = 0;
  for (const SpatialSample& q : pattern)
    sample_reach_ = std::max({sample_reach_, std::fabs(q.dx), std::fabs(q.dy)});
}

void Rasterizer::set_passes(std::int64_t frame, std::span<const Pass> passes) {
  std::vector<ObjectRecord> records;
  records.reserve(passes.size() * scene_.objects.size());
  std::vector<MotionRecord> motion;
  if (rolling_shutter_ != 0) motion.reserve(records.capacity());
  std::vector<cl_float4> offsets;
  for (const Pass& p : passes) {
    const double time = static_cast<double>(frame) + p.t;
    const std::vector<ObjectRecord> r = pack_objects(scene_, time);
    records.insert(records.end(), r.begin(), r.end());
    if (rolling_shutter_ != 0) {
      const std::vector<MotionRecord> m = pack_motion(scene_, time);
      motion.insert(motion.end(), m.begin(), m.end());
    }
    // .w: the pass time, which culled kernels compare with the tile bounds.
    offsets.push_back(cl_float4{{static_cast<float>(p.dx), static_cast<float>(p.dy),
                                 static_cast<float>(p.weight), static_cast<float>(p.t)}});
  }
  upload_into(device_, records_, records_capacity_, records);
  if (rolling_shutter_ != 0) upload_into(device_, motion_, motion_capacity_, motion);
  upload_into(device_, pass_offsets_, offsets_capacity_, offsets);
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
  kernel.setArg(9, static_cast<cl_int>(region_.width));
  kernel.setArg(10, static_cast<cl_int>(region_.height));
  kernel.setArg(11, static_cast<cl_int>(region_.x));
  kernel.setArg(12, static_cast<cl_int>(region_.y));
  kernel.setArg(13, motion_);
  kernel.setArg(14, row_shift_);
  return 15;
}

void Rasterizer::set_region(const Rect& r) {
  if (r.width < 1 || r.height < 1 || r.width > config_.width || r.height > config_.height ||
      r.x < 0 || r.y < 0 || r.x > scene_.width - r.width || r.y > scene_.height - r.height)
    throw std::invalid_argument("Rasterizer::set_region: the rectangle does not fit");
  region_ = r;
}

namespace {
// Over the buffers' whole size, whatever the region (the kernels skip the
// work-items outside it): every band of a frame in bands, the shorter last one
// too, then runs one global size, and PoCL compiles each kernel for one
// work-group size instead of one per band height.
cl::NDRange global_range(const AccumConfig& c) {
  return cl::NDRange(static_cast<std::size_t>(c.width), static_cast<std::size_t>(c.height));
}
}  // namespace

void Rasterizer::rasterize(int pass, const cl::Buffer& color) {
  if (pass < 0 || pass >= num_passes_) throw std::out_of_range("Rasterizer::rasterize: pass");
  const int next = set_scene_args(raster_, pass);
  raster_.setArg(next, color);
  device_.queue().enqueueNDRangeKernel(raster_, cl::NullRange, global_range(config_));
}

namespace {

// Rounded outward: every double in [lo, hi] rounds to a float in the result.
float float_below(double v) {
  const float f = static_cast<float>(v);
  return static_cast<double>(f) > v ? std::nextafter(f, -INFINITY) : f;
}
float float_above(double v) {
  const float f = static_cast<float>(v);
  return static_cast<double>(f) < v ? std::nextafter(f, INFINITY) : f;
}

}  // namespace

void Rasterizer::set_tiles(const TileBounds& b) {
  if (b.region.x != region_.x || b.region.y != region_.y || b.region.width != region_.width ||
      b.region.height != region_.height)
    throw std::invalid_argument("Rasterizer::set_tiles: the bounds cover another rectangle than region()");
  std::vector<TileRecord> entries(b.entries.size());
  for (std::size_t i = 0; i < entries.size(); ++i)
    entries[i] = {b.entries[i].object, float_below(b.entries[i].lo), float_above(b.entries[i].hi), 0};
  upload_into(device_, entries_, entries_capacity_, entries);
  upload_into(device_, first_, first_capacity_, b.first);
  upload_into(device_, still_flags_, flags_capacity_, b.still);
  upload_into(device_, still_, still_capacity_, b.still_tiles);
  upload_into(device_, active_, active_capacity_, b.active_tiles);
  tile_size_ = b.tile_size;
  tile_cols_ = b.cols;
  tile_rows_ = b.rows;
  bounds_still_ = static_cast<int>(b.still_tiles.size());
  bounds_active_ = static_cast<int>(b.active_tiles.size());
}

TileSet Rasterizer::tile_set(const cl::Buffer& list, int count) const {
  return {&list, count, tile_size_, tile_cols_};
}

void Rasterizer::rasterize_tiles(int pass, const TileSet& tiles, const cl::Buffer& color) {
  if (pass < 0 || pass >= num_passes_) throw std::out_of_range("Rasterizer::rasterize_tiles: pass");
  launch_tiles(raster_tiles_, pass, tiles, color);
}

void Rasterizer::accumulate_tiles(const TileSet& tiles, const cl::Buffer& accum) {
  launch_tiles(accum_tiles_, num_passes_, tiles, accum);
}

void Rasterizer::launch_tiles(cl::Kernel& kernel, int pass_or_count, const TileSet& tiles,
                              const cl::Buffer& target) {
  if (tiles.count == 0) return;
  int next = set_scene_args(kernel, pass_or_count);
  kernel.setArg(next++, target);
  kernel.setArg(next++, *tiles.tiles);
  kernel.setArg(next++, entries_);
  kernel.setArg(next++, first_);
  kernel.setArg(next, static_cast<cl_int>(tiles.cols));
  const auto t = static_cast<std::size_t>(tiles.tile_size);
  device_.queue().enqueueNDRangeKernel(kernel, cl::NullRange,
                                       cl::NDRange(t, t * static_cast<std::size_t>(tiles.count)),
                                       cl::NDRange(t, t));
}

void Rasterizer::fused_tiles(const FusedBinding& target) {
  const bool accum = target.kernel == FusedBinding::Kernel::Accum;
  cl::Kernel& k = accum ? fused_tiles_ : fused_tbuffer_tiles_;
  int next = set_scene_args(k, num_passes_);
  if (accum) k.setArg(next++, *target.accum);
  k.setArg(next++, *target.color);
  if (accum) k.setArg(next++, target.return_scale);
  k.setArg(next++, entries_);
  k.setArg(next++, first_);
  k.setArg(next, still_flags_);
  const auto t = static_cast<std::size_t>(tile_size_);
  device_.queue().enqueueNDRangeKernel(
      k, cl::NullRange,
      cl::NDRange(t * static_cast<std::size_t>(tile_cols_), t * static_cast<std::size_t>(tile_rows_)),
      cl::NDRange(t, t));
}

void Rasterizer::fused(const FusedBinding& target) {
  cl::Kernel& k = target.kernel == FusedBinding::Kernel::Accum ? fused_ : fused_tbuffer_;
  int next = set_scene_args(k, num_passes_);
  if (target.kernel == FusedBinding::Kernel::Accum) k.setArg(next++, *target.accum);
  k.setArg(next++, *target.color);
  if (target.kernel == FusedBinding::Kernel::Accum) k.setArg(next, target.return_scale);
  device_.queue().enqueueNDRangeKernel(k, cl::NullRange, global_range(config_));
}

}  // namespace accumcl
