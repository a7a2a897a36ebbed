// Exact integration: packing, the C++ reference and the device integrator.
// The per-sample arithmetic is the shared C of kernels/exact_sample.h,
// compiled here and in kernels/exact.cl.
#include "accumcl/exact.hpp"

#include "accumcl/error.hpp"

#include <math.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <variant>

namespace accumcl {
namespace {
#include "exact_common.h"
#include "exact_types.h"  // every kernels/exact/NAME.h (generated)
#include "exact_sample.h"

// The filter's support around the frame's centre, in frames from the frame
// (pack_exact_scene moves the scene's clock to it).
struct Window {
  double centre, t0, t1;
};
Window window_of(const Filter& f, const ExactFrameSpec& s) {
  const double c = s.shutter_offset;
  return {c, c + f.support_begin(), c + f.support_end()};
}

// Double-double arithmetic (hi + lo, |lo| <= ulp(hi)/2) for an object's
// state at frame k: k is exact as a double, v k and a k^2 are not.
struct Dd {
  double hi, lo;
};
Dd two_sum(double a, double b) {
  const double s = a + b, bb = s - a;
  return {s, (a - (s - bb)) + (b - bb)};
}
Dd two_prod(double a, double b) {
  const double p = a * b;
  return {p, std::fma(a, b, -p)};
}
Dd operator+(Dd a, Dd b) {
  const Dd s = two_sum(a.hi, b.hi);
  return two_sum(s.hi, s.lo + a.lo + b.lo);
}
Dd operator*(Dd a, double b) {
  const Dd p = two_prod(a.hi, b);
  return two_sum(p.hi, p.lo + a.lo * b);
}
// c0 + c1 k + c2 k^2 / 2, the motion's quadratic at t = k.
Dd quadratic_at(double c0, double c1, double c2, double k) {
  const Dd kk = two_prod(k, k);
  return Dd{c0, 0} + two_prod(c1, k) + kk * (0.5 * c2);
}
// x mod m, in [0, m).
double dd_mod(Dd x, double m) {
  double r = std::fmod(std::fmod(x.hi, m) + std::fmod(x.lo, m), m);
  if (r < 0) r += m;
  return r < m ? r : 0.0;
}


// tabulate_cdf's table with every piece padded to EXACT_CDF_DEGREE (zeros
// above its own terms), the layout exact_cdf_piece evaluates.
PiecewisePolynomial exact_cdf_table(const Filter& f) {
  PiecewisePolynomial p = tabulate_cdf(f);
  if (p.degree > EXACT_CDF_DEGREE)
    throw std::logic_error("exact_cdf_table: a CDF piece above degree " +
                           std::to_string(EXACT_CDF_DEGREE));
  std::vector<double> padded(p.pieces() * (EXACT_CDF_DEGREE + 1), 0.0);
  for (std::size_t k = 0; k < p.pieces(); ++k)
    std::copy_n(p.coeffs.begin() + static_cast<std::ptrdiff_t>(k * (p.degree + 1)), p.degree + 1,
                padded.begin() + static_cast<std::ptrdiff_t>(k * (EXACT_CDF_DEGREE + 1)));
  p.coeffs = std::move(padded);
  p.degree = EXACT_CDF_DEGREE;
  return p;
}

std::vector<double> flat_pattern(const std::vector<SpatialSample>& pattern) {
  std::vector<double> p;
  for (const SpatialSample& s : pattern) p.insert(p.end(), {s.dx, s.dy, s.weight});
  return p;
}

bool exact_moves(const ExactObject& o) {
  return o.vel[0] != 0 || o.vel[1] != 0 || o.acc[0] != 0 || o.acc[1] != 0 || o.omega != 0 ||
         o.alpha != 0;
}

// The refusal of a sample whose crossing search ran out of budget at
// objects[object - 1] (`type` its type's name). A scene of more than
// EXACT_CACHE edges searches every edge at every event, so there the steps
// are its edges times the events, and a still scene of too many edges runs
// out at its first event: the reason is then the edges, not the motion.
std::string overflow_message(const ExactScene& es, int object, const char* type) {
  long edges = 0;
  bool moves = false;
  for (const ExactObject& o : es.objects) {
    edges += exact_edge_count(&o);
    moves = moves || exact_moves(o);
  }
  const std::string who = "--integrate exact: objects[" + std::to_string(object - 1) + "] (" +
                          type + ")";
  const std::string budget = std::to_string(kExactBudget);
  if (edges > EXACT_CACHE)
    return who + ": the scene's " + std::to_string(edges) + " edges (more than " +
           std::to_string(EXACT_CACHE) +
           ", so each is searched at every event of a sample) take over " + budget +
           " search steps at one sample; use fewer edges (polygon vertices)" +
           (moves ? ", slower motion, a shorter filter" : "") + " or --integrate passes";
  return who + " crosses a sample too often within the filter's support to enumerate (over " +
         budget + " search steps); use a shorter filter, slower motion, or --integrate passes";
}

// A frame's refusal before the frame: a few of its own samples (the first
// of the pattern at the region's centre and corners, the rolling shutter's
// time of their rows) integrated here with the same budget, the centre
// first. A frame whose samples all run out of budget (a fence far too fast)
// is then refused after at most one sample's budget, about 0.1 s, instead
// of after every sample's. Returns 1 + the object whose search ran out at
// one of them, or 0. It costs five samples per frame.
int probe_exact(const ExactScene& es, const ExactCdf& F, const Window& w, const Rect& region,
                int frame_height, double rolling, const std::vector<double>& pattern) {
  if (pattern.size() < 3) return 0;
  const ExactData data{es.points.data(), es.texels.data()};
  const ExactRgb bg{es.background[0], es.background[1], es.background[2]};
  const int x0 = region.x, x1 = region.x + region.width - 1, y0 = region.y,
            y1 = region.y + region.height - 1;
  const int at[5][2] = {{(x0 + x1) / 2, (y0 + y1) / 2}, {x0, y0}, {x1, y0}, {x0, y1}, {x1, y1}};
  for (const auto& p : at) {
    Window row = w;
    if (rolling != 0.0) {
      const double shift = rolling_shutter_shift(rolling, p[1], frame_height);
      row.centre += shift, row.t0 += shift, row.t1 += shift;
    }
    ExactCount count;
    exact_sample(es.objects.data(), static_cast<int>(es.objects.size()), data, bg, &F,
                 row.centre, row.t0, row.t1, (p[0] + 0.5) + pattern[0], (p[1] + 0.5) + pattern[1],
                 kExactBudget, &count, nullptr, 0);
    if (count.overflow) return count.overflow;
  }
  return 0;
}

}  // namespace

ExactScene pack_exact_scene(const Scene& scene, std::int64_t frame) {
  ExactScene out;
  for (int k = 0; k < 3; ++k) out.background[k] = scene.background[static_cast<std::size_t>(k)];
  for (const SceneObject& o : scene.objects) {
    ExactObject r;
    std::memset(&r, 0, sizeof r);
    for (int k = 0; k < 3; ++k) r.color[k] = o.color[static_cast<std::size_t>(k)];
    const Motion& m = o.motion;
    r.pos[0] = o.position.x, r.pos[1] = o.position.y;
    r.vel[0] = m.velocity.x, r.vel[1] = m.velocity.y;
    r.acc[0] = m.acceleration.x, r.acc[1] = m.acceleration.y;
    r.angle = o.angle;
    r.omega = m.angular_velocity;
    r.alpha = m.angular_acceleration;
    if (frame != 0) {
      // The state at t = frame, so that the kernel's t counts from the
      // frame: at frame 10^12 a time k + t holds t to 10^-4 frame only, and
      // position, angle and a fence's phase, reduced in double-double, are
      // as exact there as at frame 0 (a periodic fence exactly periodic).
      const double k = static_cast<double>(frame);
      const Dd x = quadratic_at(o.position.x, m.velocity.x, m.acceleration.x, k);
      const Dd y = quadratic_at(o.position.y, m.velocity.y, m.acceleration.y, k);
      r.pos[0] = x.hi + x.lo, r.pos[1] = y.hi + y.lo;
      r.vel[0] = std::fma(m.acceleration.x, k, m.velocity.x);
      r.vel[1] = std::fma(m.acceleration.y, k, m.velocity.y);
      r.angle = dd_mod(quadratic_at(o.angle, m.angular_velocity, m.angular_acceleration, k), 1.0);
      r.omega = std::fma(m.angular_acceleration, k, m.angular_velocity);
      const Fence* f = o.as<Fence>();
      if (f && r.omega == 0.0 && r.alpha == 0.0) {
        // A fence that does not turn is its phase along its normal: the
        // nearest point of that line, reduced into one period.
        const double c = std::cos(2.0 * M_PI * r.angle), s = std::sin(2.0 * M_PI * r.angle);
        const double phase = dd_mod(x * c + y * s, f->period);
        r.pos[0] = phase * c, r.pos[1] = phase * s;
      }
    }
    r.cos0 = std::cos(2.0 * M_PI * r.angle);
    r.sin0 = std::sin(2.0 * M_PI * r.angle);
    std::visit(
        [&](const auto& shape) {
          r.type = std::decay_t<decltype(shape)>::kTypeId;
          /* the bounds' farthest corner, unless the type knows better */
          const Box b = shape.bounds();
          r.reach = b.unbounded ? EXACT_NONE
                                : std::sqrt(std::max(b.x0 * b.x0, b.x1 * b.x1) +
                                            std::max(b.y0 * b.y0, b.y1 * b.y1));
          shape.pack_exact(r, out);
        },
        o.shape);
    out.objects.push_back(r);
  }
  return out;
}

std::vector<double> reference_exact(const Scene& scene, const Filter& filter,
                                    const std::vector<SpatialSample>& pattern,
                                    const ExactFrameSpec& spec, int channels, ExactStats* stats,
                                    std::optional<Rect> region) {
  const Rect r = region.value_or(Rect{0, 0, scene.width, scene.height});
  const ExactScene es = pack_exact_scene(scene, spec.frame);
  const PiecewisePolynomial cdf = exact_cdf_table(filter);
  ExactCdf F;
  F.knots = cdf.knots.data();
  F.coeffs = cdf.coeffs.data();
  F.pieces = static_cast<int>(cdf.pieces());
  const ExactData data{es.points.data(), es.texels.data()};
  const ExactRgb bg{es.background[0], es.background[1], es.background[2]};
  const Window w = window_of(filter, spec);
  std::vector<double> out(static_cast<std::size_t>(r.width) * r.height * channels, 0.0);
  const std::vector<double> flat = flat_pattern(pattern);
  double total = 0;
  std::int64_t most = 0;
  int overflow = 0;
  for (int py = r.y; py < r.y + r.height; ++py)
    for (int px = r.x; px < r.x + r.width; ++px) {
      ExactPixelCount count;
      Window row = w;  // the kernel's per-row shift, the same arithmetic
      if (spec.rolling_shutter != 0.0) {
        const double shift = rolling_shutter_shift(spec.rolling_shutter, py, scene.height);
        row.centre += shift, row.t0 += shift, row.t1 += shift;
      }
      const ExactRgb sum = exact_pixel(es.objects.data(), static_cast<int>(es.objects.size()), data,
                                       bg, &F, row.centre, row.t0, row.t1, px, py, flat.data(),
                                       static_cast<int>(pattern.size()), kExactBudget, &count);
      overflow = std::max(overflow, count.overflow);
      if (overflow && !stats)  // refused at the first sample that ran out
        throw InputError(
            overflow_message(es, overflow, scene.objects[std::size_t(overflow - 1)].type_name()));
      total += static_cast<double>(count.events);
      most = std::max<std::int64_t>(most, count.most);
      double* o = out.data() +
                  (static_cast<std::size_t>(py - r.y) * r.width + (px - r.x)) * channels;
      const double c[3] = {sum.r, sum.g, sum.b};
      for (int k = 0; k < channels; ++k) o[k] = k < 3 ? c[k] : 1.0;
    }
  if (stats) {
    stats->mean_events = total / std::max<double>(1.0, double(r.width) * r.height * pattern.size());
    stats->max_events = most;
    stats->overflow_object = overflow;
  }
  return out;
}

std::vector<double> reference_exact_events(const Scene& scene, double x, double y, double t0,
                                           double t1) {
  const ExactScene es = pack_exact_scene(scene);
  const ExactData data{es.points.data(), es.texels.data()};
  const ExactCdf none{nullptr, nullptr, 0};  // the weights do not matter here
  std::vector<double> trace(1 << 16);
  ExactCount count;
  exact_sample(es.objects.data(), static_cast<int>(es.objects.size()), data, ExactRgb{0, 0, 0},
               &none, 0.5 * (t0 + t1), t0, t1, x, y, kExactBudget, &count, trace.data(),
               static_cast<int>(trace.size()));
  if (count.overflow) throw InputError("reference_exact_events: search budget exceeded");
  if (count.events > static_cast<long>(trace.size()))
    throw InputError("reference_exact_events: more events than it records");
  trace.resize(static_cast<std::size_t>(count.events));
  return trace;
}

std::vector<std::string> ExactIntegrator::kernel_files() {
  std::vector<std::string> files{"exact_fp64.cl", "object_records.h", "exact_common.h"};
  for (const std::string& f : kernel_files_under("exact")) files.push_back(f);
  files.push_back("exact_sample.h");
  files.push_back("exact.cl");
  return files;
}

ExactIntegrator::ExactIntegrator(const Device& device, const Scene& scene,
                                 std::shared_ptr<const Filter> filter,
                                 const std::vector<SpatialSample>& pattern, double shutter_offset,
                                 int channels, double rolling_shutter, int rows)
    : device_(device),
      filter_(std::move(filter)),
      offset_(shutter_offset),
      rolling_(rolling_shutter),
      width_(scene.width),
      height_(scene.height),
      channels_(channels),
      pattern_size_(static_cast<int>(pattern.size())),
      rows_(rows > 0 ? std::min(rows, scene.height) : scene.height),
      region_{0, 0, scene.width, rows_},
      source_(scene) {
  if (!device.info().fp64)
    throw InputError("--integrate exact needs double precision (cl_khr_fp64), which " +
                     device.info().name + " lacks; use --integrate passes or another --device");
  const std::uint64_t out_bytes =
      std::uint64_t(scene.width) * rows_ * std::uint64_t(channels) * sizeof(double);
  const DeviceInfo& d = device.info();
  if ((d.max_alloc && out_bytes > d.max_alloc) || (d.global_mem && 2 * out_bytes > d.global_mem))
    throw InputError("--integrate exact: scene " + std::to_string(scene.width) + "x" +
                     std::to_string(rows_) + " needs a " +
                     std::to_string(out_bytes >> 20) + " MiB double-precision frame, more than " +
                     d.name + " allows");
  scene_ = pack_exact_scene(scene, packed_frame_);
  const ExactScene& es = scene_;
  for (int k = 0; k < 3; ++k) background_[k] = es.background[k];
  num_objects_ = static_cast<int>(es.objects.size());
  cdf_ = exact_cdf_table(*filter_);
  const PiecewisePolynomial& cdf = cdf_;
  cdf_pieces_ = static_cast<int>(cdf.pieces());
  flat_pattern_ = flat_pattern(pattern);
  program_ = device.program(kernel_files(), "-DCHANNELS=" + std::to_string(channels));
  kernel_ = cl::Kernel(program_, "exact_render");
  objects_ = device.upload(es.objects);
  points_ = device.upload(es.points);
  texels_ = device.upload(es.texels);
  pattern_ = device.upload(flat_pattern_);
  knots_ = device.upload(cdf.knots);
  coeffs_ = device.upload(cdf.coeffs);
  const std::size_t pixels = static_cast<std::size_t>(width_) * rows_;
  out_ = cl::Buffer(device.context(), CL_MEM_READ_WRITE, pixels * channels * sizeof(double));
  events_sum_ = cl::Buffer(device.context(), CL_MEM_READ_WRITE, pixels * sizeof(cl_int));
  events_max_ = cl::Buffer(device.context(), CL_MEM_READ_WRITE, pixels * sizeof(cl_int));
  overflow_ = cl::Buffer(device.context(), CL_MEM_READ_WRITE, sizeof(cl_int));
  for (const SceneObject& o : scene.objects) type_names_.push_back(o.type_name());
}

void ExactIntegrator::pack_frame(std::int64_t frame) {
  if (frame == packed_frame_) return;
  // The objects' state at the frame; their points and texels stay as they
  // are, on the host and on the device.
  scene_.objects = pack_exact_scene(source_, frame).objects;
  packed_frame_ = frame;
  device_.queue().enqueueWriteBuffer(objects_, CL_TRUE, 0,
                                     scene_.objects.size() * sizeof(ExactObject),
                                     scene_.objects.data());
}

// The frame's window, after the host's probe; then the arguments both
// kernels share, up to the rolling shutter's D (the next is argument a).
int ExactIntegrator::set_scene_args(cl::Kernel& k, std::int64_t frame) {
  pack_frame(frame);
  const Window w = window_of(*filter_, {frame, offset_});
  const ExactCdf F{cdf_.knots.data(), cdf_.coeffs.data(), cdf_pieces_};
  // The host's probe once per frame and region (--samples auto launches the
  // list and tile kernels for one frame).
  const bool probed = probed_ && probed_frame_ == frame && probed_region_.x == region_.x &&
                      probed_region_.y == region_.y && probed_region_.width == region_.width &&
                      probed_region_.height == region_.height;
  if (!probed) {
    if (const int o = probe_exact(scene_, F, w, region_, height_, rolling_, flat_pattern_))
      throw InputError(overflow_message(scene_, o, type_names_[std::size_t(o - 1)]));
    probed_ = true;
    probed_frame_ = frame;
    probed_region_ = region_;
  }
  const cl_int zero = 0;
  device_.queue().enqueueFillBuffer(overflow_, zero, 0, sizeof zero);
  int a = 0;
  k.setArg(a++, objects_);
  k.setArg(a++, static_cast<cl_int>(num_objects_));
  k.setArg(a++, points_);
  k.setArg(a++, texels_);
  for (double b : background_) k.setArg(a++, b);
  k.setArg(a++, pattern_);
  k.setArg(a++, static_cast<cl_int>(pattern_size_));
  k.setArg(a++, knots_);
  k.setArg(a++, coeffs_);
  k.setArg(a++, static_cast<cl_int>(cdf_pieces_));
  k.setArg(a++, w.centre);
  k.setArg(a++, w.t0);
  k.setArg(a++, w.t1);
  k.setArg(a++, rolling_);
  return a;
}

// The event counts of the first `n` entries, into stats_; refuses the
// frame where a sample ran out of budget.
void ExactIntegrator::read_events(const cl::Buffer& sum_buf, const cl::Buffer& max_buf, std::size_t n,
                                  std::vector<cl_int>& sum, std::vector<cl_int>& most) {
  sum.resize(n);
  most.resize(n);
  cl_int overflow = 0;
  if (n > 0) {
    device_.queue().enqueueReadBuffer(sum_buf, CL_TRUE, 0, n * sizeof(cl_int), sum.data());
    device_.queue().enqueueReadBuffer(max_buf, CL_TRUE, 0, n * sizeof(cl_int), most.data());
  }
  device_.queue().enqueueReadBuffer(overflow_, CL_TRUE, 0, sizeof overflow, &overflow);
  if (overflow)
    throw InputError(overflow_message(scene_, overflow, type_names_[std::size_t(overflow - 1)]));
  double total = 0;
  stats_.max_events = 0;
  for (std::size_t i = 0; i < n; ++i) {
    total += sum[i];
    stats_.max_events = std::max<std::int64_t>(stats_.max_events, most[i]);
  }
  stats_.mean_events = total / std::max<double>(1.0, double(n) * pattern_size_);
  stats_.overflow_object = 0;
}

void ExactIntegrator::enqueue(std::int64_t frame) {
  int a = set_scene_args(kernel_, frame);
  kernel_.setArg(a++, static_cast<cl_int>(region_.width));
  kernel_.setArg(a++, static_cast<cl_int>(region_.height));
  kernel_.setArg(a++, static_cast<cl_int>(region_.x));
  kernel_.setArg(a++, static_cast<cl_int>(region_.y));
  kernel_.setArg(a++, static_cast<cl_int>(height_));
  kernel_.setArg(a++, static_cast<cl_long>(kExactBudget));
  kernel_.setArg(a++, out_);
  kernel_.setArg(a++, events_sum_);
  kernel_.setArg(a++, events_max_);
  kernel_.setArg(a++, overflow_);
  // Over the buffers' size, whatever the region (the kernel skips the rest):
  // one global size for every band, so one work-group size to compile.
  device_.queue().enqueueNDRangeKernel(kernel_, cl::NullRange,
                                       cl::NDRange(static_cast<std::size_t>(width_),
                                                   static_cast<std::size_t>(rows_)));
  // The region's pixels (the buffers' first ones; a shorter last band
  // leaves the rest of them as they were).
  std::vector<cl_int> sum, most;
  read_events(events_sum_, events_max_, static_cast<std::size_t>(region_.width) * region_.height, sum, most);
}

// render_pixels' and render_tiles' buffers, grown to n entries (whole
// groups of 64 work-items; the kernels skip the entries past n).
void ExactIntegrator::reserve_list(std::size_t n) {
  if (n <= list_capacity_) return;
  list_capacity_ = (n + 255) / 256 * 256;
  list_pixels_ = cl::Buffer(device_.context(), CL_MEM_READ_ONLY, list_capacity_ * sizeof(cl_int2));
  list_out_ = cl::Buffer(device_.context(), CL_MEM_READ_WRITE,
                         list_capacity_ * std::size_t(channels_) * sizeof(double));
  list_sum_ = cl::Buffer(device_.context(), CL_MEM_READ_WRITE, list_capacity_ * sizeof(cl_int));
  list_max_ = cl::Buffer(device_.context(), CL_MEM_READ_WRITE, list_capacity_ * sizeof(cl_int));
}

// The values and event counts of the first n entries of the list buffers.
ExactPixels ExactIntegrator::read_list(std::size_t n) {
  ExactPixels r;
  r.values.resize(n * std::size_t(channels_));
  device_.queue().enqueueReadBuffer(list_out_, CL_TRUE, 0, r.values.size() * sizeof(double), r.values.data());
  std::vector<cl_int> most;
  read_events(list_sum_, list_max_, n, r.events, most);
  return r;
}

ExactPixels ExactIntegrator::render_pixels(std::int64_t frame, std::span<const std::array<int, 2>> pixels) {
  const std::size_t n = pixels.size();
  if (n == 0) return {};
  for (const auto& p : pixels)
    if (p[0] < 0 || p[0] >= width_ || p[1] < 0 || p[1] >= height_)
      throw std::invalid_argument("ExactIntegrator::render_pixels: a pixel outside the frame");
  if (!list_kernel_()) list_kernel_ = cl::Kernel(program_, "exact_render_list");
  reserve_list(n);
  std::vector<cl_int2> xy(n);
  for (std::size_t i = 0; i < n; ++i) xy[i] = {{pixels[i][0], pixels[i][1]}};
  device_.queue().enqueueWriteBuffer(list_pixels_, CL_TRUE, 0, n * sizeof(cl_int2), xy.data());
  int a = set_scene_args(list_kernel_, frame);
  list_kernel_.setArg(a++, list_pixels_);
  list_kernel_.setArg(a++, static_cast<cl_int>(n));
  list_kernel_.setArg(a++, static_cast<cl_int>(height_));
  list_kernel_.setArg(a++, static_cast<cl_long>(kExactBudget));
  list_kernel_.setArg(a++, list_out_);
  list_kernel_.setArg(a++, list_sum_);
  list_kernel_.setArg(a++, list_max_);
  list_kernel_.setArg(a++, overflow_);
  device_.queue().enqueueNDRangeKernel(list_kernel_, cl::NullRange,
                                       cl::NDRange((n + 63) / 64 * 64), cl::NDRange(64));
  return read_list(n);
}

ExactPixels ExactIntegrator::render_tiles(std::int64_t frame, std::span<const std::int32_t> tiles,
                                          int tile_size, int cols) {
  if (tiles.empty()) return {};
  const std::size_t per = std::size_t(tile_size) * std::size_t(tile_size);
  const std::size_t n = tiles.size() * per;
  if (!tile_kernel_()) tile_kernel_ = cl::Kernel(program_, "exact_render_tiles");
  reserve_list(n);
  // The tile numbers go where render_pixels puts its coordinates.
  device_.queue().enqueueWriteBuffer(list_pixels_, CL_TRUE, 0, tiles.size() * sizeof(std::int32_t), tiles.data());
  int a = set_scene_args(tile_kernel_, frame);
  tile_kernel_.setArg(a++, list_pixels_);
  tile_kernel_.setArg(a++, static_cast<cl_int>(cols));
  tile_kernel_.setArg(a++, static_cast<cl_int>(width_));
  tile_kernel_.setArg(a++, static_cast<cl_int>(height_));
  tile_kernel_.setArg(a++, static_cast<cl_long>(kExactBudget));
  tile_kernel_.setArg(a++, list_out_);
  tile_kernel_.setArg(a++, list_sum_);
  tile_kernel_.setArg(a++, list_max_);
  tile_kernel_.setArg(a++, overflow_);
  device_.queue().enqueueNDRangeKernel(
      tile_kernel_, cl::NullRange, cl::NDRange(std::size_t(tile_size), std::size_t(tile_size) * tiles.size()),
      cl::NDRange(std::size_t(tile_size), std::size_t(tile_size)));
  return read_list(n);
}

void ExactIntegrator::set_region(const Rect& r) {
  if (r.width < 1 || r.height < 1 || r.width > width_ || r.height > rows_ || r.x < 0 || r.y < 0 ||
      r.x > width_ - r.width || r.y > height_ - r.height)
    throw std::invalid_argument("ExactIntegrator::set_region: the rectangle does not fit");
  region_ = r;
}

std::vector<double> ExactIntegrator::download_exact() const {
  std::vector<double> out(static_cast<std::size_t>(width_) * rows_ * channels_);
  device_.queue().enqueueReadBuffer(out_, CL_TRUE, 0, out.size() * sizeof(double), out.data());
  return out;
}

Image ExactIntegrator::download() const {
  const std::vector<double> d = download_exact();
  Image img(width_, rows_, channels_);
  for (std::size_t i = 0; i < d.size(); ++i) img.pixels[i] = static_cast<float>(d[i]);
  return img;
}

RenderStats ExactIntegrator::last_stats() const {
  RenderStats s;
  s.frames = 1;
  s.event_samples = double(region_.width) * double(region_.height) * double(pattern_size_);
  s.events = stats_.mean_events * s.event_samples;
  s.max_events = stats_.max_events;
  return s;
}

}  // namespace accumcl
