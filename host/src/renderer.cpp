#include "accumcl/renderer.hpp"

#include "accumcl/error.hpp"
#include "accumcl/exact.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <cmath>
#include <fstream>
#include <limits>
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

bool joint_passes(const RenderOptions& o) {
  return o.schedule.joint && o.integrate == Integrate::Passes;
}

std::shared_ptr<const Filter> spatial_of(const RenderOptions& o) {
  return o.spatial ? o.spatial : parse_filter(kDefaultSpatialFilter);
}

// What the process may still allocate: MemAvailable of /proc/meminfo (what
// can be allocated without swapping), and at most its data limit (ulimit -d,
// which counts the heap and private mappings); 0 when neither is known.
std::uint64_t host_available_bytes() {
  std::uint64_t available = 0;
  std::ifstream in("/proc/meminfo");
  for (std::string key; in >> key;) {
    std::uint64_t kib = 0;
    in >> kib;
    if (key == "MemAvailable:") {
      available = kib * 1024;
      break;
    }
    in.ignore(std::numeric_limits<std::streamsize>::max(), '\n');
  }
  rlimit data{};
  if (::getrlimit(RLIMIT_DATA, &data) == 0 && data.rlim_cur != RLIM_INFINITY)
    available = available ? std::min<std::uint64_t>(available, data.rlim_cur) : data.rlim_cur;
  return available;
}

// Every device buffer must fit the device's largest allocation, and all of
// them its memory; a frame must fit the host's memory.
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
  // The host holds each frame as floats (download_color) and, for an 8-bit
  // file, its bytes; a CPU device's buffers live in host memory too. A frame
  // that fits the device may not fit the machine (16384^2 RGB fp64: 12.8 GB).
  const std::uint64_t host = elements * 4 + elements + ((d.type & CL_DEVICE_TYPE_CPU) ? color + acc : 0);
  const std::uint64_t available = host_available_bytes();
  if (available && host > available)
    throw InputError("scene " + std::to_string(c.width) + "x" + std::to_string(c.height) +
                     " is too large for this machine: a frame needs " + mib(host) +
                     " of host memory, the process may allocate " + mib(available) +
                     " (MemAvailable, ulimit -d)");
}

}  // namespace

Hardware parse_hardware(std::string_view s) {
  if (s == "accum") return {};
  if (s.rfind("tbuffer:", 0) == 0) return {Hardware::Kind::TBuffer, parse_tbuffer_samples(s.substr(8))};
  if (s == "tbuffer") throw InputError("--hardware tbuffer needs its size: tbuffer:2|4|8");
  throw InputError("--hardware " + std::string(s) +
                   ": expected accum, tbuffer:2, tbuffer:4 or tbuffer:8");
}

Integrate parse_integrate(std::string_view s) {
  if (s == "passes") return Integrate::Passes;
  if (s == "exact") return Integrate::Exact;
  throw InputError("--integrate " + std::string(s) + ": expected passes or exact");
}

std::string to_string(Integrate i) { return i == Integrate::Exact ? "exact" : "passes"; }

std::string to_string(const Hardware& h) {
  return h.kind == Hardware::Kind::Accum ? "accum" : "tbuffer:" + std::to_string(h.buffers);
}

Renderer::Renderer(const Device& device, Scene scene, RenderOptions options)
    : device_(device),
      options_(std::move(options)),
      config_(make_config(scene, options_)),
      // --joint point-samples each pass; exact integration has no passes and
      // keeps the per-pixel pattern.
      pattern_(make_spatial_pattern(
          joint_passes(options_) ? nullptr : spatial_of(options_).get(),
          joint_passes(options_) ? 1 : options_.spatial_samples)),
      scene_(std::move(scene)) {
  if (!options_.filter) options_.filter = parse_filter("comb");
  options_.schedule.spatial = spatial_of(options_);
  if (!(std::abs(options_.rolling_shutter) <= kMaxRollingShutter))  // also NaN and inf
    throw InputError("--rolling-shutter must be a finite number of frames, at most " +
                     std::to_string(static_cast<int>(kMaxRollingShutter)) + " either way");
  if (options_.rolling_shutter != 0 && options_.integrate != Integrate::Exact)
    throw InputError("--rolling-shutter works with --integrate exact only so far (the pass, fused and "
                     "T-buffer paths would need each row's own time in the raster kernels)");
  if (options_.integrate == Integrate::Exact) {
    if (options_.hardware.kind == Hardware::Kind::TBuffer)
      throw InputError("--integrate exact integrates exactly and emulates no hardware: leave out "
                       "--hardware " + to_string(options_.hardware) + " (or use --integrate passes)");
    if (options_.fused)
      throw InputError("--integrate exact has no passes to fuse: leave out --fused");
    integrator_ = std::make_unique<ExactIntegrator>(device, scene_, options_.filter, pattern_,
                                                    options_.schedule.shutter_offset,
                                                    config_.channels, options_.rolling_shutter);
    return;
  }
  check_fits(device, config_);
  rasterizer_ = std::make_unique<Rasterizer>(device, scene_, config_);
  rasterizer_->set_pattern(pattern_);
  if (options_.hardware.kind == Hardware::Kind::TBuffer)
    target_ = std::make_unique<TBuffer>(device, config_, options_.hardware.buffers);
  else
    target_ = std::make_unique<AccumBuffer>(device, config_);
  integrator_ = std::make_unique<PassIntegrator>(
      *rasterizer_, *target_, [this](std::int64_t frame) { return schedule(frame); }, options_.fused,
      options_.cull);
}

Renderer::~Renderer() = default;

Schedule Renderer::schedule(std::int64_t frame) const {
  return make_schedule(*options_.filter, options_.schedule, frame);
}

void Renderer::finish() const {
  device_.queue().finish();
}

RenderStats render_frames(Renderer& renderer, const FrameRange& range, const FrameSink& sink) {
  RenderStats stats;
  if (range.last < range.first) return stats;
  // size() saturates where last - first + 1 would overflow; the loop counts
  // up from first (never past last), so no frame number wraps either.
  const std::int64_t total = range.size();
  const auto t0 = std::chrono::steady_clock::now();
  std::int64_t i = 0;
  if (sink.passes)
    renderer.set_pass_progress([&](std::int64_t done, std::int64_t n) { sink.passes(i, total, done, n); });
  struct Unset {  // the callback refers to this frame's locals
    Renderer& r;
    bool set;
    ~Unset() {
      if (set) r.set_pass_progress({});
    }
  } unset{renderer, bool(sink.passes)};
  for (; i < total; ++i) {
    if (sink.progress) sink.progress(i, total);
    const std::int64_t k = range.first + i;
    if (sink.skip && sink.skip(k)) {
      ++stats.skipped;
      continue;
    }
    Image img = renderer.render(k);
    const FrameStats f = renderer.integrator().last_stats();
    stats.passes += f.passes;
    stats.pixel_passes += f.pixel_passes;
    stats.mean_events += f.mean_events;  // divided by the frames rendered below
    stats.max_events = std::max(stats.max_events, f.max_events);
    sink.store(k, std::move(img));
    ++stats.frames;
  }
  if (stats.frames > 0) stats.mean_events /= double(stats.frames);
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (sink.progress) sink.progress(total, total);
  return stats;
}

void Renderer::check_split() const {
  if (options_.integrate == Integrate::Exact)
    throw InputError("--integrate exact has no passes to split: use --split frames");
  if (options_.hardware.kind == Hardware::Kind::TBuffer)
    throw InputError("--hardware " + to_string(options_.hardware) +
                     " averages its M sub-buffers at scan-out, it keeps no sum to split: use "
                     "--hardware accum or --split frames");
  check_accum_split(config_);
}

std::vector<std::uint8_t> Renderer::accumulate_part(std::int64_t frame, int part, int parts) {
  check_split();
  if (parts < 1 || part < 0 || part >= parts)
    throw std::invalid_argument("Renderer::accumulate_part: part " + std::to_string(part) +
                                " of " + std::to_string(parts));
  const auto n = static_cast<std::uint64_t>(schedule(frame).passes.size());
  const auto begin = static_cast<std::size_t>(n * static_cast<std::uint64_t>(part) /
                                              static_cast<std::uint64_t>(parts));
  const auto end = static_cast<std::size_t>(n * static_cast<std::uint64_t>(part + 1) /
                                            static_cast<std::uint64_t>(parts));
  auto& pass = static_cast<PassIntegrator&>(*integrator_);
  pass.enqueue_part(frame, begin, end);
  return static_cast<const AccumBuffer&>(*target_).download_accum_raw();
}

Image Renderer::return_parts(const std::vector<std::vector<std::uint8_t>>& parts) {
  check_split();
  if (parts.empty()) throw std::invalid_argument("Renderer::return_parts: no parts");
  std::vector<std::uint8_t> sum = parts.front();
  for (std::size_t p = 1; p < parts.size(); ++p) add_accum_raw(config_, sum, parts[p]);
  auto& buffer = static_cast<AccumBuffer&>(*target_);
  buffer.upload_accum_raw(sum);
  buffer.ret(1.0f);
  return buffer.download_color();
}

Image Renderer::render(std::int64_t frame) {
  integrator_->enqueue(frame);
  return integrator_->download();
}

}  // namespace accumcl
