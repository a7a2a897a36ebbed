#include "accumcl/renderer.hpp"

#include "accumcl/error.hpp"
#include "accumcl/tile_bounds.hpp"
#include "accumcl/bands.hpp"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <span>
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

std::string bytes_text(std::uint64_t b) {
  if (b < (std::uint64_t(1) << 20)) return std::to_string(b) + " bytes";
  return std::to_string((b + (1 << 20) - 1) >> 20) + " MiB";
}

// The rows of each band of a frame (accumcl/bands.hpp) whose device buffers
// need row_bytes[i] bytes a row each: the whole height when they fit the
// device (each its largest allocation, lowered by `max_alloc` when that is
// set, all of them half its memory) and, on a CPU device, whose buffers live
// in host memory, the host beside the frame; else bands that fit. The frame
// itself must fit the host: the host holds it as floats (the assembled
// Image) and, for an 8-bit file, its bytes; that is refused, not split.
// kHostReserve is kept for the process itself: PoCL, LLVM compiling kernels,
// OpenImageIO (docs/reliability.md: the data limit a render needs to start).
constexpr std::uint64_t kHostReserve = std::uint64_t(256) << 20;

int plan_rows(const Device& device, const AccumConfig& c, std::span<const std::uint64_t> row_bytes,
              std::uint64_t max_alloc) {
  const DeviceInfo& d = device.info();
  const auto elements = static_cast<std::uint64_t>(c.width) * c.height * c.channels;
  const std::uint64_t image = elements * 4 + elements;
  const std::string size = std::to_string(c.width) + "x" + std::to_string(c.height);
  const std::uint64_t available = host_available_bytes();
  auto too_large_for_host = [&](std::uint64_t need) {
    return InputError("scene " + size + " is too large for this machine: a frame needs " +
                      bytes_text(need) + " of host memory (the frame as floats and as 8-bit values, and 256 MiB for the process itself), the process may allocate " +
                      bytes_text(available) + " (MemAvailable, ulimit -d)");
  };
  if (available && image + kHostReserve > available) throw too_large_for_host(image + kHostReserve);
  std::uint64_t sum = 0, largest = 0;
  for (std::uint64_t b : row_bytes) sum += b, largest = std::max(largest, b);
  BufferLimits limits;
  limits.per_buffer = d.max_alloc;
  if (max_alloc && (!limits.per_buffer || max_alloc < limits.per_buffer)) limits.per_buffer = max_alloc;
  limits.in_all = d.global_mem / 2;
  if ((d.type & CL_DEVICE_TYPE_CPU) && available) {
    // A band's buffers and its downloaded copy (floats), beside the frame.
    const std::uint64_t per_row = sum + static_cast<std::uint64_t>(c.width) * c.channels * 4;
    limits.rows = (available - image - kHostReserve) / per_row;
    if (limits.rows == 0) throw too_large_for_host(image + kHostReserve + per_row);
  }
  const int rows = band_rows(c.height, row_bytes, limits, kTileSize);
  if (rows == 0)
    throw InputError("scene " + size + " is too large for the device even in bands of one row: a row's buffers need " +
                     bytes_text(sum) + " (the largest " + bytes_text(largest) + "); " + d.name +
                     " allows " + bytes_text(limits.per_buffer) + " per buffer" +
                     (max_alloc && limits.per_buffer == max_alloc ? " (ACCUMCL_MAX_ALLOC_BYTES)" : "") +
                     ", " + bytes_text(limits.in_all) + " in all");
  return rows;
}

}  // namespace

Hardware parse_hardware(std::string_view s) {
  if (s == "accum") return {};
  if (s.rfind("tbuffer:", 0) == 0) return {Hardware::Kind::TBuffer, parse_tbuffer_samples(s.substr(8))};
  if (s == "tbuffer") throw InputError("--hardware tbuffer needs its size: tbuffer:2|4|8");
  throw InputError("--hardware " + std::string(s) +
                   ": expected accum, tbuffer:2, tbuffer:4 or tbuffer:8");
}

Integrate parse_integrate(std::string_view s) { return {integrator_kind(s).name()}; }

std::string to_string(const Integrate& i) { return i.name; }

std::string to_string(const Hardware& h) {
  return h.kind == Hardware::Kind::Accum ? "accum" : "tbuffer:" + std::to_string(h.buffers);
}

namespace {

// The options as the renderer uses them: the comb when no filter is given,
// the spatial filter's default, a lens in the schedule where the scene's
// camera has an aperture (the one place that decides it, for render and
// study alike), and what the kind decides itself.
RenderOptions resolved(RenderOptions o, const Scene& scene) {
  if (!o.filter) o.filter = parse_filter("comb");
  if (!o.schedule.spatial) o.schedule.spatial = parse_filter(kDefaultSpatialFilter);
  o.schedule.lens = scene.world && scene.world->camera.aperture > 0;
  integrator_kind_of(o).resolve(o);
  return o;
}

// --joint point-samples each pass: a kind without passes keeps the pattern.
std::vector<SpatialSample> pattern_of(const IntegratorKind& kind, const RenderOptions& o) {
  const bool joint = o.schedule.joint && kind.has_passes();
  return make_spatial_pattern(joint ? nullptr : o.schedule.spatial.get(), joint ? 1 : o.spatial_samples);
}

}  // namespace

Renderer::Renderer(const Device& device, Scene scene, RenderOptions options)
    : device_(device),
      options_(resolved(std::move(options), scene)),
      kind_(&integrator_kind_of(options_)),
      config_(make_config(scene, options_)),
      pattern_(pattern_of(*kind_, options_)),
      scene_(std::move(scene)) {
  // The per-buffer limit: the option's or $ACCUMCL_MAX_ALLOC_BYTES, the lower.
  std::uint64_t max_alloc = max_alloc_from_environment();
  if (options_.max_alloc_bytes && (!max_alloc || options_.max_alloc_bytes < max_alloc))
    max_alloc = options_.max_alloc_bytes;
  if (!(std::abs(options_.rolling_shutter) <= kMaxRollingShutter))  // also NaN and inf
    throw InputError("--rolling-shutter must be a finite number of frames, at most " +
                     std::to_string(static_cast<int>(kMaxRollingShutter)) + " either way");
  if (options_.schedule.table && (!kind_->has_passes() || options_.auto_samples))
    throw InputError("--schedule: a table of passes is drawn by --integrate passes with a fixed --samples; --integrate " +
                     to_string(options_.integrate) + (options_.auto_samples ? " with --samples auto" : "") +
                     " does not draw it");
  kind_->check(options_, config_);
  kind_->check_scene(scene_, options_);
  const int rows = plan_rows(device, config_, kind_->row_bytes(options_, config_), max_alloc);
  kind_->check_bands(config_, rows);
  AccumConfig band = config_;
  band.height = rows;
  inner_ = kind_->create({device_, scene_, options_, band, pattern_,
                          [this](std::int64_t frame) { return schedule(frame); }});
  split_bands(rows);
}

void Renderer::split_bands(int rows) {
  bands_ = row_bands(config_.width, config_.height, rows);
  integrator_ = inner_.get();
  if (bands_.size() > 1) {
    banded_ = std::make_unique<BandedIntegrator>(*inner_, config_.width, config_.height,
                                               config_.channels, bands_);
    integrator_ = banded_.get();
  }
}

Renderer::~Renderer() = default;

Schedule Renderer::schedule(std::int64_t frame) const {
  return make_schedule(*options_.filter, options_.schedule, frame);
}

std::optional<Schedule> Renderer::drawn_schedule(std::int64_t frame) const {
  if (!kind_->has_passes()) return std::nullopt;
  return schedule(frame);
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
    stats.merge(renderer.integrator().last_stats());
    sink.store(k, std::move(img));
  }
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (sink.progress) sink.progress(total, total);
  return stats;
}

void Renderer::check_split() const { kind_->check_split(options_, config_); }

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
  if (bands_.size() == 1) return inner_->accumulate_part(frame, begin, end);
  // A frame in bands: each band's partial sum into its rows of the frame's.
  const std::size_t row = static_cast<std::size_t>(config_.width) * config_.channels *
                          accum_bytes_per_element(config_.accum);
  std::vector<std::uint8_t> raw(row * static_cast<std::size_t>(config_.height));
  for (const Rect& b : bands_) {
    inner_->set_region(b);
    const std::vector<std::uint8_t> part = inner_->accumulate_part(frame, begin, end);
    std::memcpy(raw.data() + row * static_cast<std::size_t>(b.y), part.data(),
                row * static_cast<std::size_t>(b.height));
  }
  return raw;
}

Image Renderer::return_parts(const std::vector<std::vector<std::uint8_t>>& parts) {
  check_split();
  if (parts.empty()) throw std::invalid_argument("Renderer::return_parts: no parts");
  std::vector<std::uint8_t> sum = parts.front();
  for (std::size_t p = 1; p < parts.size(); ++p) add_accum_raw(config_, sum, parts[p]);
  if (bands_.size() == 1) return inner_->return_sum(sum);
  // A frame in bands: each band's rows of the sum RETURNed in the band's buffer.
  const std::size_t row = static_cast<std::size_t>(config_.width) * config_.channels *
                          accum_bytes_per_element(config_.accum);
  const std::size_t floats = static_cast<std::size_t>(config_.width) * config_.channels;
  Image out(config_.width, config_.height, config_.channels);
  // The buffers' rows: the first band's (the last may be shorter).
  std::vector<std::uint8_t> slice(row * static_cast<std::size_t>(bands_.front().height));
  for (const Rect& b : bands_) {
    std::memcpy(slice.data(), sum.data() + row * static_cast<std::size_t>(b.y),
                row * static_cast<std::size_t>(b.height));
    const Image part = inner_->return_sum(slice);
    std::memcpy(out.pixels.data() + floats * static_cast<std::size_t>(b.y), part.pixels.data(),
                floats * static_cast<std::size_t>(b.height) * sizeof(float));
  }
  return out;
}

Image Renderer::render(std::int64_t frame) {
  integrator_->enqueue(frame);
  return integrator_->download();
}

}  // namespace accumcl
