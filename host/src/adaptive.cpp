#include "accumcl/adaptive.hpp"

#include "accumcl/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>

namespace accumcl {
namespace {

// A whole-string number: strtod's syntax, nothing after it.
bool read_number(const std::string& text, double& x) {
  if (text.empty() || text.front() == ' ') return false;
  char* end = nullptr;
  x = std::strtod(text.c_str(), &end);
  return *end == '\0';
}

}  // namespace

bool is_auto_samples(std::string_view word) { return word.substr(0, 4) == "auto"; }

AutoSamples parse_auto_samples(std::string_view word) {
  const std::string w(word);
  const std::string bad = "--samples: '" + echo(w) + "' ";
  AutoSamples a;
  if (w == "auto") return a;
  if (w.rfind("auto:", 0) != 0) throw InputError(bad + "is not N or auto[:TOL]");
  const std::string t = w.substr(5);
  double x = 0;
  const auto slash = t.find('/');
  bool ok;
  if (slash == std::string::npos) {
    ok = read_number(t, x);
  } else {
    double num = 0, den = 0;
    ok = read_number(t.substr(0, slash), num) && read_number(t.substr(slash + 1), den);
    if (ok && den == 0)
      throw InputError(bad + "divides by zero: the tolerance must be positive, 0 < TOL <= 1 (default 1/512)");
    x = ok ? num / den : 0;
  }
  if (!ok) throw InputError(bad + "has no tolerance after 'auto:' (want a number or A/B, 0 < TOL <= 1)");
  if (!(x > 0 && x <= 1))  // also NaN
    throw InputError(bad + "is out of range: the tolerance is in colour units, 0 < TOL <= 1 (default 1/512)");
  a.tolerance = x;
  return a;
}

void check_max_samples(std::int64_t n) {
  if (n < 2 || n > kMaxAutoSamples)
    throw InputError("--max-samples " + std::to_string(n) + " is out of range (want 2 to " +
                     std::to_string(kMaxAutoSamples) + ": at least one doubling to estimate the error from)");
}

std::vector<std::int64_t> refinement_levels(std::int64_t max) {
  if (max <= 1) return {1};
  std::vector<std::int64_t> levels;
  for (std::int64_t n = std::min(kFirstPasses, max / 2); n < max; n *= 2) levels.push_back(n);
  levels.push_back(max);
  return levels;
}

AdaptiveIntegrator::AdaptiveIntegrator(std::unique_ptr<PassRenderer> rasterizer, std::unique_ptr<AccumBuffer> buffer,
                                       ScheduleOf schedule, AutoSamples samples,
                                       std::unique_ptr<ExactIntegrator> exact)
    : own_rasterizer_(std::move(rasterizer)),
      own_buffer_(std::move(buffer)),
      rasterizer_(*own_rasterizer_),
      buffer_(*own_buffer_),
      schedule_(std::move(schedule)),
      samples_(samples),
      exact_(std::move(exact)) {
  const AccumConfig& c = buffer_.config();
  if (c.accum != AccumFormat::Fp64 || c.color != ColorFormat::Fp32)
    throw std::invalid_argument("AdaptiveIntegrator: needs fp64 accumulation of an fp32 colour buffer");
}

TileSet AdaptiveIntegrator::upload_tiles(const std::vector<std::int32_t>& tiles) {
  const std::size_t bytes = std::max<std::size_t>(tiles.size() * sizeof(std::int32_t), 16);
  const Device& d = buffer_.device();
  if (bytes > tile_list_capacity_) {
    tile_list_ = cl::Buffer(d.context(), CL_MEM_READ_ONLY, bytes);
    tile_list_capacity_ = bytes;
  }
  if (!tiles.empty())
    d.queue().enqueueWriteBuffer(tile_list_, CL_TRUE, 0, tiles.size() * sizeof(std::int32_t), tiles.data());
  return {&tile_list_, static_cast<int>(tiles.size()), kTileSize, cols_};
}

namespace {

// Prefix sums of the weights as the kernel reads them (fp32), in the
// kernel's order: W[N] normalises the first N passes' sum.
std::vector<double> prefix_weights(std::span<const Pass> passes) {
  std::vector<double> W(passes.size() + 1, 0.0);
  for (std::size_t i = 0; i < passes.size(); ++i) W[i + 1] = W[i] + static_cast<double>(static_cast<float>(passes[i].weight));
  return W;
}

}  // namespace

// The elements of tile k of `b` (the whole frame: its rows of the frame's
// width, every channel).
template <class F>
void AdaptiveIntegrator::for_elements(const TileBounds& b, std::int32_t k, F&& f) const {
  const std::size_t width = static_cast<std::size_t>(rasterizer_.scene().width);
  const std::size_t channels = static_cast<std::size_t>(rasterizer_.channels());
  const Rect r = b.rect(k);
  for (int y = r.y; y < r.y + r.height; ++y)
    for (std::size_t e = (std::size_t(y) * width + std::size_t(r.x)) * channels,
                     end = (std::size_t(y) * width + std::size_t(r.x + r.width)) * channels;
         e < end; ++e)
      f(e);
}

// Only still objects reach a still tile: one pass (any time) is every pass.
void AdaptiveIntegrator::draw_still(std::int64_t frame, const Pass& first, const std::vector<std::int32_t>& still,
                                    std::vector<double>& weight) {
  if (still.empty()) return;
  Pass one = first;
  one.weight = 1.0;
  rasterizer_.set_passes(frame, std::span<const Pass>(&one, 1));
  rasterizer_.accumulate_tiles(upload_tiles(still), buffer_.accum_buffer());
  for (std::int32_t k : still) {
    tile_passes_[static_cast<std::size_t>(k)] = 1;
    weight[static_cast<std::size_t>(k)] = 1.0;
  }
}

// The passes a tile of `segments` segments per sample is predicted to need
// for TOL: the colour of a sample jumps segments - 1 times over the frame's
// window, by up to one colour unit, and N stratified passes miss each jump's
// time by up to 1/N of its weight with signs that do not line up, an error of
// about sqrt(segments - 1) / N; at least the first estimate's passes, at
// most the cap.
double predicted_passes(double segments, double tol, double first_estimate, double cap) {
  const double n = std::sqrt(std::max(segments - 1.0, 0.0)) / tol;
  return std::clamp(n, first_estimate, std::max(first_estimate, cap));
}

// The cheap look: exact integration at a few pixels of each active tile,
// whose events per sample price the tile's exact integration. Tiles whose
// exact cost is below what the first error estimate takes in passes are
// returned (to be integrated exactly) and leave `active`.
std::vector<std::int32_t> AdaptiveIntegrator::probe(std::int64_t frame, const TileBounds& b,
                                                    std::vector<std::int32_t>& active) {
  probe_pixels_.clear();
  probe_first_.assign(tile_passes_.size() + 1, 0);
  exact_cost_.assign(tile_passes_.size(), 0.0);
  if (!exact_ || active.empty()) return {};
  std::vector<std::int32_t> count(tile_passes_.size(), 0);
  for (std::int32_t k : active) {
    const Rect r = b.rect(k);
    // Quarter points of the tile, without repeats in a narrow edge tile.
    const int xs[2] = {r.x + r.width / 4, r.x + (3 * r.width) / 4};
    const int ys[2] = {r.y + r.height / 4, r.y + (3 * r.height) / 4};
    for (int j = 0; j < 2; ++j)
      for (int i = 0; i < 2; ++i) {
        if ((i == 1 && xs[1] == xs[0]) || (j == 1 && ys[1] == ys[0])) continue;
        probe_pixels_.push_back({xs[i], ys[j]});
        ++count[static_cast<std::size_t>(k)];
      }
  }
  for (std::size_t k = 0; k < count.size(); ++k) probe_first_[k + 1] = probe_first_[k] + count[k];
  // probe_pixels_ was filled in `active` order, which is ascending.
  const ExactPixels pr = exact_->render_pixels(frame, probe_pixels_);
  probe_values_ = pr.values;
  const double samples = double(exact_->pattern_size());
  const std::vector<std::int64_t> levels = refinement_levels(samples_.max_samples);
  const double first_estimate = double(levels.size() > 1 ? levels[1] : levels.back());
  std::vector<std::int32_t> exact, passes;
  for (std::int32_t k : active) {
    double most = 0;
    for (std::int32_t i = probe_first_[static_cast<std::size_t>(k)]; i < probe_first_[static_cast<std::size_t>(k) + 1]; ++i)
      most = std::max(most, double(pr.events[static_cast<std::size_t>(i)]) / samples);
    const double cost = kExactPassesPerEvent * (1.0 + most);
    exact_cost_[static_cast<std::size_t>(k)] = cost;
    (cost <= predicted_passes(most, samples_.tolerance, first_estimate, double(samples_.max_samples)) ? exact : passes)
        .push_back(k);
  }
  active = std::move(passes);
  return exact;
}

// The largest difference between tile k's estimate (acc / wn) and the exact
// values at its probe pixels; 0 without probes.
double AdaptiveIntegrator::probe_error(std::int32_t k, const std::vector<double>& acc, double wn) const {
  if (probe_first_.empty()) return 0;
  const std::size_t width = static_cast<std::size_t>(rasterizer_.scene().width);
  const std::size_t channels = static_cast<std::size_t>(rasterizer_.channels());
  double err = 0;
  for (std::int32_t i = probe_first_[static_cast<std::size_t>(k)]; i < probe_first_[static_cast<std::size_t>(k) + 1]; ++i) {
    const auto& p = probe_pixels_[static_cast<std::size_t>(i)];
    const std::size_t e = (std::size_t(p[1]) * width + std::size_t(p[0])) * channels;
    for (std::size_t c = 0; c < channels; ++c)
      err = std::max(err, std::fabs(acc[e + c] / wn - probe_values_[std::size_t(i) * channels + c]));
  }
  return err;
}

// The tiles that chose exact integration, into acc (weight 1).
void AdaptiveIntegrator::integrate_exact(std::int64_t frame, const TileBounds& b,
                                         const std::vector<std::int32_t>& tiles, std::vector<double>& acc,
                                         std::vector<double>& weight) {
  if (tiles.empty()) return;
  const ExactPixels ex = exact_->render_tiles(frame, tiles, b.tile_size, b.cols);
  const std::size_t width = static_cast<std::size_t>(rasterizer_.scene().width);
  const std::size_t channels = static_cast<std::size_t>(rasterizer_.channels());
  const std::size_t ts = static_cast<std::size_t>(b.tile_size);
  double events = 0, samples = 0;
  for (std::size_t g = 0; g < tiles.size(); ++g) {
    const std::int32_t k = tiles[g];
    tile_choice_[static_cast<std::size_t>(k)] = TileChoice::Exact;
    weight[static_cast<std::size_t>(k)] = 1.0;
    const Rect r = b.rect(k);
    const int x0 = (k % b.cols) * b.tile_size, y0 = (k / b.cols) * b.tile_size;
    for (int y = r.y; y < r.y + r.height; ++y)
      for (int x = r.x; x < r.x + r.width; ++x) {
        const std::size_t i = (g * ts + std::size_t(y - y0)) * ts + std::size_t(x - x0);
        const std::size_t e = (std::size_t(y) * width + std::size_t(x)) * channels;
        for (std::size_t c = 0; c < channels; ++c) acc[e + c] = ex.values[i * channels + c];
        events += ex.events[i];
      }
    samples += double(r.width) * r.height;
  }
  stats_.events += events;
  stats_.event_samples += samples * double(exact_->pattern_size());
  stats_.max_events = std::max(stats_.max_events, exact_->exact_stats().max_events);
}

// The rounds: every active tile draws the next passes, and those whose
// estimate has settled (or that reached the last level) stop. Returns the
// accumulation buffer as the last round left it (empty when no round ran).
std::vector<double> AdaptiveIntegrator::refine(std::int64_t frame, std::span<const Pass> passes,
                                               const std::vector<double>& W, const TileBounds& b,
                                               std::vector<std::int32_t> active, std::vector<double>& weight,
                                               std::vector<std::int32_t>& to_exact) {
  const Scene& scene = rasterizer_.scene();
  const double tol = samples_.tolerance;
  std::vector<double> acc;
  // The estimate E(N) of the elements of the tiles still refining.
  std::vector<double> prev(static_cast<std::size_t>(scene.width) * scene.height * rasterizer_.channels(), 0.0);
  // Per tile, the largest |E(N) - E(N/2)| of the round before (inf: none yet).
  std::vector<double> last_diff(tile_passes_.size(), std::numeric_limits<double>::infinity());
  const std::vector<std::int64_t> levels = refinement_levels(static_cast<std::int64_t>(passes.size()));
  std::int64_t begin = 0;
  for (std::size_t j = 0; j < levels.size() && !active.empty(); ++j) {
    const std::int64_t end = levels[j];
    rasterizer_.set_passes(frame, passes.subspan(static_cast<std::size_t>(begin),
                                                 static_cast<std::size_t>(end - begin)));
    rasterizer_.accumulate_tiles(upload_tiles(active), buffer_.accum_buffer());
    acc = buffer_.download_accum();
    const bool last = j + 1 == levels.size();
    const double wn = W[static_cast<std::size_t>(end)], wp = W[static_cast<std::size_t>(begin)];
    // A prefix whose signed weights do not sum to a positive number (a
    // filter with negative lobes, few passes) gives no estimate: refine on.
    const bool estimable = wn > 0 && (j == 0 || wp > 0);
    if (last && !(wn > 0))
      throw InputError("the weights of the first " + std::to_string(end) +
                       " passes do not sum to a positive number; use more --max-samples");
    std::vector<std::int32_t> next;
    for (std::int32_t k : active) {
      double err = std::numeric_limits<double>::infinity();
      double& before = last_diff[static_cast<std::size_t>(k)];
      if (j > 0 && estimable) {
        double diff = 0;
        for_elements(b, k, [&](std::size_t e) { diff = std::max(diff, std::fabs(acc[e] / wn - prev[e])); });
        // A difference that is small by chance (the new passes fell where
        // the old ones did) is caught by the one before, halved as the
        // error of a step's estimate falls like 1/N.
        err = std::max(diff, before / 2);
        before = diff;
        // Nor does a tile stop whose estimate misses the probes' exact values.
        err = std::max(err, probe_error(k, acc, wn));
      } else {
        before = std::numeric_limits<double>::infinity();
      }
      // With exact integration at hand: a tile whose remaining passes,
      // predicted from its error falling as 1/N, cost more than integrating
      // it exactly, switches (and a tile that would be capped does).
      const double remaining = std::isfinite(err) ? double(end) * (err / tol - 1.0) : 0.0;
      if (exact_ && !(err <= tol) &&
          (last || remaining > exact_cost_[static_cast<std::size_t>(k)])) {
        to_exact.push_back(k);
        tile_passes_[static_cast<std::size_t>(k)] = end;  // drawn before it switched
      } else if (err <= tol || last) {
        tile_passes_[static_cast<std::size_t>(k)] = end;
        weight[static_cast<std::size_t>(k)] = wn;
        if (!(err <= tol)) count_capped(k, b);
      } else {
        next.push_back(k);
        if (wn > 0) for_elements(b, k, [&](std::size_t e) { prev[e] = acc[e] / wn; });
      }
    }
    active = std::move(next);
    begin = end;
  }
  return acc;
}

// Tile k stopped by --max-samples above the tolerance.
void AdaptiveIntegrator::count_capped(std::int32_t k, const TileBounds& b) {
  TilePassStats& ts = stats_.tiles;
  const Rect r = b.rect(k);
  ts.capped.add({r.x, r.y, r.x + r.width, r.y + r.height});
  ++ts.capped_tiles;
  ts.capped_pixels += b.pixels(k);
  ts.capped_frames = 1;
}

// Each tile's sum divided by its passes' weight, and the frame's stats.
void AdaptiveIntegrator::finish_frame(const std::vector<double>& acc, const std::vector<double>& weight,
                                      const TileBounds& b) {
  const Scene& scene = rasterizer_.scene();
  TilePassStats& ts = stats_.tiles;
  const std::size_t ntiles = tile_passes_.size();
  image_ = Image(scene.width, scene.height, rasterizer_.channels());
  std::int64_t pixel_passes = 0, total = 0;
  ts.min = std::numeric_limits<std::int64_t>::max();
  for (std::size_t k = 0; k < ntiles; ++k) {
    const double w = weight[k];
    for_elements(b, static_cast<std::int32_t>(k), [&](std::size_t e) { image_.pixels[e] = static_cast<float>(acc[e] / w); });
    const TileChoice c = tile_choice_[k];
    (c == TileChoice::Exact ? ts.exact_tiles : c == TileChoice::Still ? ts.still_tiles : ts.pass_tiles) += 1;
    // Passes drawn count, also those of a tile that then switched to exact.
    const std::int64_t p = tile_passes_[k];
    pixel_passes += b.pixels(static_cast<int>(k)) * p;
    if (c == TileChoice::Exact) continue;
    total += p;
    ts.min = std::min(ts.min, p);
    ts.max = std::max(ts.max, p);
  }
  const std::int64_t drawn = ts.pass_tiles + ts.still_tiles;
  if (drawn == 0) ts.min = 0;
  ts.mean = drawn ? double(total) / double(drawn) : 0.0;
  stats_.passes = ts.max;
  stats_.pixel_passes = pixel_passes;
}

void AdaptiveIntegrator::enqueue(std::int64_t frame) {
  const Schedule s = schedule_(frame);
  const std::span<const Pass> passes(s.passes);
  const std::vector<double> W = prefix_weights(passes);
  const TileBounds b = rasterizer_.tile_bounds(frame, passes);
  rasterizer_.set_tiles(b);
  cols_ = b.cols;
  rows_ = b.rows;
  const auto ntiles = static_cast<std::size_t>(b.tiles());
  tile_passes_.assign(ntiles, 0);
  std::vector<double> weight(ntiles, 0.0);  // W of each tile's last pass count
  std::vector<std::int32_t> still = b.still_tiles, active = b.active_tiles;
  // The comb's one pass is the whole integral.
  if (passes.size() == 1) {
    still.insert(still.end(), active.begin(), active.end());
    active.clear();
  }
  buffer_.clear(0.0f);
  tile_choice_.assign(ntiles, TileChoice::Still);
  for (std::int32_t k : active) tile_choice_[static_cast<std::size_t>(k)] = TileChoice::Passes;
  stats_ = {};
  stats_.frames = 1;
  stats_.tiles.tiles = static_cast<int>(ntiles);
  stats_.tiles.frames = ntiles > 0;
  stats_.tiles.passes_only = exact_ ? 0 : 1;
  draw_still(frame, passes[0], still, weight);
  std::vector<std::int32_t> to_exact = probe(frame, b, active);
  std::vector<double> acc = refine(frame, passes, W, b, std::move(active), weight, to_exact);
  if (acc.empty()) acc = buffer_.download_accum();
  integrate_exact(frame, b, to_exact, acc, weight);
  finish_frame(acc, weight, b);
  rasterizer_.take_stats(stats_);
}

void AdaptiveIntegrator::set_region(const Rect& region) {
  const Scene& scene = rasterizer_.scene();
  if (region.x != 0 || region.y != 0 || region.width != scene.width || region.height != scene.height)
    throw std::invalid_argument("AdaptiveIntegrator: renders whole frames only");
  rasterizer_.set_region(region);
}

// A frame-sized one-channel image holding at each pixel value(k) of its tile k.
template <class F>
Image AdaptiveIntegrator::per_tile_image(F&& value) const {
  const Scene& scene = rasterizer_.scene();
  Image img(scene.width, scene.height, 1);
  for (int y = 0; y < scene.height; ++y)
    for (int x = 0; x < scene.width; ++x) {
      const std::size_t k = static_cast<std::size_t>((y / kTileSize) * cols_ + x / kTileSize);
      img.at(x, y, 0) = k < tile_passes_.size() ? value(k) : 0.0f;
    }
  return img;
}

Image AdaptiveIntegrator::tile_choice_image() const {
  return per_tile_image([&](std::size_t k) { return static_cast<float>(tile_choice_[k]); });
}

Image AdaptiveIntegrator::tile_pass_image() const {
  return per_tile_image([&](std::size_t k) { return static_cast<float>(tile_passes_[k]); });
}

}  // namespace accumcl
