// MeshRenderer (accumcl/mesh_renderer.hpp): 3D scenes' passes, from the
// triangle source through setup and the host's bins to kernels/mesh_raster.cl.
#include "accumcl/mesh_renderer.hpp"

#include "accumcl/error.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "mesh_setup.hpp"

namespace accumcl {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void add_stats(PipelineStats& a, const PipelineStats& b) {
  a.submitted += b.submitted;
  a.culled += b.culled;
  a.clipped += b.clipped;
  a.degenerate += b.degenerate;
  a.drawn += b.drawn;
}

constexpr double kInf = std::numeric_limits<double>::infinity();

}  // namespace

// A still mesh's triangles (shared by the passes with its offset).
struct MeshRenderer::StillMesh {
  bool valid = false;
  double dx = 0, dy = 0, lu = 0, lv = 0;
  int begin = 0, end = 0, range = 0;
  PipelineStats stats;
  std::vector<std::vector<int>> rows;  // rolling shutter: its triangles by region row

  // Made at pass p's jitter and lens offset.
  bool at(const Pass& p) const { return valid && dx == p.dx && dy == p.dy && lu == p.lu && lv == p.lv; }
};

struct MeshRenderer::Impl {
  cl::Program program;
  cl::Kernel raster, fused, fused_tbuffer, raster_tiles, fused_tiles, fused_tbuffer_tiles, accum_tiles;
  cl::Buffer tris, attrs, list, first, pass_info, pattern, texels, textures, still_flags, still, active;
  std::size_t tris_cap = 0, attrs_cap = 0, list_cap = 0, first_cap = 0, info_cap = 0, flags_cap = 0, still_cap = 0,
              active_cap = 0;
  int pattern_size = 0;
  double reach = 0;
  int num_passes = 0;
  std::vector<MeshTri> host_tris;
  std::vector<MeshAttr> host_attrs;
  // Per pass (and region row, with a rolling shutter): its triangles in
  // submission order.
  std::vector<std::vector<int>> order;
  // Without one: the triangle ranges [first, second) made, and per pass the
  // ranges it draws, in submission order (a shared range binned once).
  std::vector<std::pair<int, int>> ranges;
  std::vector<std::vector<int>> segments;
  std::vector<ScreenTriangle> scratch;  // the vertex stage's output for one mesh
  // Kept from call to call (no rolling shutter): the still meshes at the
  // first pass's offset, triangles [0, prefix_end), ranges [0,
  // prefix_ranges), the triangles on the device, their bins for bins_region
  // and bins_reach.
  std::vector<StillMesh> kept;
  std::size_t prefix_end = 0, prefix_ranges = 0, device_prefix = 0;
  std::vector<MeshBins> prefix_bins;
  Rect bins_region;
  double bins_reach = -1;
  std::int64_t frame = 0;
  std::vector<Pass> passes;  // set last
  MeshTiles tiles;                      // the bins' grid (region_'s)
  std::int64_t bin_entries = 0;
  int bounds_still = 0, bounds_active = 0, bounds_cols = 0;
};

MeshRenderer::MeshRenderer(const Device& device, const Scene& scene, const AccumConfig& config,
                           MeshSceneInfo info, MeshTriangleSource source, double rolling_shutter)
    : device_(device), scene_(scene), config_(config), info_(std::move(info)),
      source_(std::move(source)), rolling_shutter_(rolling_shutter), impl_(std::make_unique<Impl>()) {
  if (config.channels < 1 || config.channels > 4) throw InputError("channels must be 1 to 4");
  if (config.width < 1 || config.height < 1 || config.width > scene.width ||
      config.height > scene.height)
    throw std::invalid_argument("MeshRenderer: the buffer size exceeds the scene's");
  if (static_cast<int>(info_.moving.size()) != info_.meshes)
    throw std::invalid_argument("MeshRenderer: one moving flag per mesh");
  region_ = {0, 0, config.width, config.height};
  Impl& m = *impl_;
  m.program = device.program(kernel_files(), build_options());
  m.raster = cl::Kernel(m.program, "mesh_raster");
  m.fused = cl::Kernel(m.program, "mesh_fused");
  m.fused_tbuffer = cl::Kernel(m.program, "mesh_fused_tbuffer");
  m.raster_tiles = cl::Kernel(m.program, "mesh_raster_tiles");
  m.fused_tiles = cl::Kernel(m.program, "mesh_fused_tiles");
  m.fused_tbuffer_tiles = cl::Kernel(m.program, "mesh_fused_tbuffer_tiles");
  m.accum_tiles = cl::Kernel(m.program, "mesh_accum_tiles");
  std::vector<MeshTexture> table;
  std::vector<float> texels;
  pack_textures(info_.textures, table, texels);
  m.textures = device.upload(table);
  m.texels = device.upload(texels);
  set_pattern({{0.0, 0.0, 1.0}});
  set_passes(0, {});
}

MeshRenderer::~MeshRenderer() = default;

std::vector<std::string> MeshRenderer::kernel_files() {
  return {"accum_ops.cl", "raster_store.cl", "mesh_raster.h", "mesh_raster.cl"};
}

std::string MeshRenderer::build_options() const {
  // Correctly rounded division: the perspective divide equals the C++
  // reference's on every device.
  return accum_build_options(config_) + " -DCHANNELS=" + std::to_string(config_.channels) +
         " -cl-fp32-correctly-rounded-divide-sqrt";
}

void MeshRenderer::set_region(const Rect& r) {
  if (r.width < 1 || r.height < 1 || r.width > config_.width || r.height > config_.height ||
      r.x < 0 || r.y < 0 || r.x > scene_.width - r.width || r.y > scene_.height - r.height)
    throw std::invalid_argument("MeshRenderer::set_region: the rectangle does not fit");
  const bool rows_change = r.y != region_.y || r.height != region_.height;
  region_ = r;
  // A rolling shutter's triangles are made per region row.
  if (rolling_shutter_ != 0 && rows_change && !impl_->passes.empty()) {
    const std::vector<Pass> p = impl_->passes;
    set_passes(impl_->frame, p);
  } else {
    rebin();
  }
}

void MeshRenderer::set_pattern(const std::vector<SpatialSample>& pattern) {
  Impl& m = *impl_;
  std::vector<cl_float4> p;
  for (const SpatialSample& s : pattern)
    p.push_back(cl_float4{{static_cast<float>(s.dx), static_cast<float>(s.dy),
                           static_cast<float>(s.weight), 0.0f}});
  m.pattern = device_.upload(p);
  m.pattern_size = static_cast<int>(pattern.size());
  const double before = m.reach;
  m.reach = 0;
  for (const SpatialSample& q : pattern) m.reach = std::max({m.reach, std::fabs(q.dx), std::fabs(q.dy)});
  if (m.reach != before) rebin();
}

namespace {

PassView view_of(std::int64_t frame, const Pass& p) {
  return {static_cast<double>(frame) + p.t, p.dx, p.dy, p.lu, p.lv};
}

}  // namespace

// A still mesh seen by a still camera gives the same triangles in every
// pass (and row) with the same jitter and lens offset: made once, shared.
bool MeshRenderer::shared_mesh(int k) const {
  return !info_.camera_moves && !info_.moving[static_cast<std::size_t>(k)];
}

// Whether a triangle spanning sample rows [ymin, ymax] (1/256 px) can reach
// a sample of region row y: the rows its samples lie in, with a margin of
// two steps for the snap.
bool MeshRenderer::reaches_row(double ymin, double ymax, int y) const {
  const double reach = impl_->reach;
  return ymin <= (region_.y + y + 0.5 + reach) * 256.0 + 2.0 && ymax >= (region_.y + y + 0.5 - reach) * 256.0 - 2.0;
}

// Mesh k at `view` set up and appended; only the triangles reaching region
// row `row` (-1: every one).
void MeshRenderer::append_mesh(int k, const PassView& view, int row, PipelineStats& st) {
  Impl& m = *impl_;
  m.scratch.clear();
  source_(k, view, m.scratch, st);
  for (const ScreenTriangle& s : m.scratch) {
    MeshTri t;
    MeshAttr a;
    if (!make_mesh_tri(s, t, a)) {
      ++st.degenerate;
      --st.drawn;
    } else if (row < 0 || reaches_row(t.ymin, t.ymax, row)) {
      m.host_tris.push_back(t);
      m.host_attrs.push_back(a);
    }
  }
  if (m.host_tris.size() > static_cast<std::size_t>(std::numeric_limits<int>::max() / 2))
    throw InputError("a pass set holds more than 2^30 triangles; use fewer passes per launch");
}

// Still mesh k made at pass p into c: its triangles one range (and, with a
// rolling shutter, sorted by the region rows they reach).
void MeshRenderer::make_shared(int k, std::int64_t frame, const Pass& p, StillMesh& c) {
  Impl& m = *impl_;
  c = StillMesh{true, p.dx, p.dy, p.lu, p.lv, static_cast<int>(m.host_tris.size()), 0, 0, {}, {}};
  append_mesh(k, view_of(frame, p), -1, c.stats);
  c.end = static_cast<int>(m.host_tris.size());
  c.range = static_cast<int>(m.ranges.size());
  m.ranges.emplace_back(c.begin, c.end);
  if (rolling_shutter_ == 0) return;
  const int units = region_.height;
  c.rows.assign(static_cast<std::size_t>(units), {});
  for (int i = c.begin; i < c.end; ++i) {
    const MeshTri& t = m.host_tris[static_cast<std::size_t>(i)];
    for (int y = 0; y < units; ++y)
      if (reaches_row(t.ymin, t.ymax, y)) c.rows[static_cast<std::size_t>(y)].push_back(i);
  }
}

// Without a rolling shutter, the still meshes at the first pass's jitter
// and lens offset stay from one call to the next (frames, chunks of
// passes): they lead the triangles, on the host and the device, with
// their bins, and are made again only when that offset changes.
void MeshRenderer::keep_shared_prefix(std::int64_t frame, std::span<const Pass> passes) {
  Impl& m = *impl_;
  const bool rolling = rolling_shutter_ != 0;
  bool keep = !rolling && !passes.empty() && static_cast<int>(m.kept.size()) == info_.meshes;
  for (int k = 0; keep && k < info_.meshes; ++k)
    if (shared_mesh(k)) keep = m.kept[static_cast<std::size_t>(k)].at(passes[0]);
  if (keep) {
    m.host_tris.resize(m.prefix_end);
    m.host_attrs.resize(m.prefix_end);
    m.ranges.resize(m.prefix_ranges);
    return;
  }
  m.host_tris.clear();
  m.host_attrs.clear();
  m.ranges.clear();
  m.kept.assign(static_cast<std::size_t>(info_.meshes), StillMesh{});
  m.device_prefix = 0;
  m.prefix_bins.clear();
  if (!rolling && !passes.empty())
    for (int k = 0; k < info_.meshes; ++k)
      if (shared_mesh(k)) make_shared(k, frame, passes[0], m.kept[static_cast<std::size_t>(k)]);
  m.prefix_end = m.host_tris.size();
  m.prefix_ranges = m.ranges.size();
}

// Pass p's triangles: the shared meshes' ranges (made where this offset is
// new), the moving meshes made at the pass's time (with a rolling shutter,
// at each region row's time).
void MeshRenderer::add_pass(std::int64_t frame, const Pass& p, std::vector<StillMesh>& made) {
  Impl& m = *impl_;
  const bool rolling = rolling_shutter_ != 0;
  const int units = rolling ? region_.height : 1;  // orders per pass
  const PassView view = view_of(frame, p);
  const std::size_t base = m.order.size();
  if (rolling) m.order.resize(base + static_cast<std::size_t>(units));
  std::vector<int>& segments = m.segments.emplace_back();
  for (int k = 0; k < info_.meshes; ++k) {
    if (shared_mesh(k)) {
      StillMesh& c = made[static_cast<std::size_t>(k)];
      if (!c.at(p)) make_shared(k, frame, p, c);
      add_stats(pipeline_, c.stats);
      add_stats(untaken_, c.stats);
      if (!rolling) {
        segments.push_back(c.range);
        continue;
      }
      for (int y = 0; y < units; ++y) {
        std::vector<int>& o = m.order[base + static_cast<std::size_t>(y)];
        o.insert(o.end(), c.rows[static_cast<std::size_t>(y)].begin(), c.rows[static_cast<std::size_t>(y)].end());
      }
      continue;
    }
    if (!rolling) {
      PipelineStats st;
      const int begin = static_cast<int>(m.host_tris.size());
      append_mesh(k, view, -1, st);
      add_stats(pipeline_, st);
      add_stats(untaken_, st);
      segments.push_back(static_cast<int>(m.ranges.size()));
      m.ranges.emplace_back(begin, static_cast<int>(m.host_tris.size()));
      continue;
    }
    // Rolling shutter: each row of the region at its own time, the
    // triangles that reach it; the pass's counts are its centre row's.
    for (int y = 0; y < units; ++y) {
      PassView at = view;
      at.time += rolling_shutter_shift(rolling_shutter_, region_.y + y, scene_.height);
      PipelineStats st;
      const int begin = static_cast<int>(m.host_tris.size());
      append_mesh(k, at, y, st);
      if (y == units / 2) {
        add_stats(pipeline_, st);
        add_stats(untaken_, st);
      }
      std::vector<int>& o = m.order[base + static_cast<std::size_t>(y)];
      for (int i = begin; i < static_cast<int>(m.host_tris.size()); ++i) o.push_back(i);
    }
  }
}

// The triangles to the device: only those past the kept prefix when it is
// there already and the buffers did not grow.
void MeshRenderer::upload_triangles() {
  Impl& m = *impl_;
  const std::size_t tri_bytes = std::max<std::size_t>(m.host_tris.size() * sizeof(MeshTri), 16);
  if (tri_bytes > m.tris_cap || m.device_prefix != m.prefix_end) {
    upload_into(device_, m.tris, m.tris_cap, m.host_tris);
    upload_into(device_, m.attrs, m.attrs_cap, m.host_attrs);
    m.device_prefix = m.prefix_end;
  } else if (m.host_tris.size() > m.prefix_end) {
    const std::size_t n = m.host_tris.size() - m.prefix_end;
    device_.queue().enqueueWriteBuffer(m.tris, CL_TRUE, m.prefix_end * sizeof(MeshTri), n * sizeof(MeshTri),
                                       m.host_tris.data() + m.prefix_end);
    device_.queue().enqueueWriteBuffer(m.attrs, CL_TRUE, m.prefix_end * sizeof(MeshAttr), n * sizeof(MeshAttr),
                                       m.host_attrs.data() + m.prefix_end);
  }
}

void MeshRenderer::set_passes(std::int64_t frame, std::span<const Pass> passes) {
  Impl& m = *impl_;
  const auto t0 = std::chrono::steady_clock::now();
  m.frame = frame;
  m.passes.assign(passes.begin(), passes.end());
  m.order.clear();
  m.segments.clear();
  pipeline_ = {};
  keep_shared_prefix(frame, passes);
  std::vector<StillMesh> made = m.kept;
  std::vector<cl_float4> pass_info;
  for (const Pass& p : passes) {
    add_pass(frame, p, made);
    pass_info.push_back(cl_float4{{static_cast<float>(p.dx), static_cast<float>(p.dy),
                                   static_cast<float>(p.weight), static_cast<float>(p.t)}});
  }
  m.num_passes = static_cast<int>(passes.size());
  upload_triangles();
  upload_into(device_, m.pass_info, m.info_cap, pass_info);
  vertex_seconds_ = seconds_since(t0);
  rebin();
}

void MeshRenderer::rebin() {
  Impl& m = *impl_;
  const auto t0 = std::chrono::steady_clock::now();
  const bool rolling = rolling_shutter_ != 0;
  m.tiles = mesh_tiles(region_, kMeshBin, rolling ? 1 : kMeshBin);
  std::vector<int> first, list, scratch;
  const std::size_t per_pass = static_cast<std::size_t>(m.tiles.rows) * static_cast<std::size_t>(m.tiles.cols + 1);
  first.reserve(static_cast<std::size_t>(m.num_passes) * per_pass);
  if (!rolling) {
    // Each range binned once; a pass's bin lists its ranges' in order.
    // The kept ranges' bins stay while the region and the reach do.
    const bool same = m.prefix_bins.size() == m.prefix_ranges && m.bins_region.x == region_.x &&
                      m.bins_region.y == region_.y && m.bins_region.width == region_.width &&
                      m.bins_region.height == region_.height && m.bins_reach == m.reach;
    if (!same) {
      m.prefix_bins.assign(m.prefix_ranges, MeshBins{});
      for (std::size_t r = 0; r < m.prefix_ranges; ++r)
        bin_range(m.host_tris, m.ranges[r].first, m.ranges[r].second, region_, m.tiles, m.reach, m.prefix_bins[r]);
      m.bins_region = region_;
      m.bins_reach = m.reach;
    }
    std::vector<MeshBins> bins(m.ranges.size());
    for (std::size_t r = 0; r < m.ranges.size(); ++r)
      if (r >= m.prefix_ranges)
        bin_range(m.host_tris, m.ranges[r].first, m.ranges[r].second, region_, m.tiles, m.reach, bins[r]);
    auto bins_of = [&](std::size_t r) -> const MeshBins& { return r < m.prefix_ranges ? m.prefix_bins[r] : bins[r]; };
    std::size_t total = 0;
    for (const std::vector<int>& seg : m.segments)
      for (int r : seg) total += bins_of(static_cast<std::size_t>(r)).list.size();
    if (total > static_cast<std::size_t>(std::numeric_limits<int>::max()))
      throw InputError("the passes' triangle bins exceed 2^31 entries; use fewer passes per launch");
    list.reserve(total);
    for (const std::vector<int>& seg : m.segments)
      for (int row = 0; row < m.tiles.rows; ++row) {
        for (int col = 0; col < m.tiles.cols; ++col) {
          first.push_back(static_cast<int>(list.size()));
          const auto k = static_cast<std::size_t>(row * m.tiles.cols + col);
          for (int r : seg) {
            const MeshBins& b = bins_of(static_cast<std::size_t>(r));
            list.insert(list.end(), b.list.begin() + b.first[k], b.list.begin() + b.first[k + 1]);
          }
        }
        first.push_back(static_cast<int>(list.size()));
      }
  } else {
    // One row of bins per region row, from that row's order.
    const MeshTiles row{m.tiles.cols, 1, kMeshBin, 1};
    for (std::size_t u = 0; u < m.order.size(); ++u) {
      const int y = static_cast<int>(u % static_cast<std::size_t>(region_.height));
      bin_pass(m.host_tris, m.order[u], Rect{region_.x, region_.y + y, region_.width, 1}, row, m.reach, first,
               list, scratch);
    }
  }
  if (first.empty()) first.assign(per_pass, 0);
  m.bin_entries = static_cast<std::int64_t>(list.size());
  upload_into(device_, m.first, m.first_cap, first);
  upload_into(device_, m.list, m.list_cap, list);
  bin_seconds_ = seconds_since(t0);
}

std::int64_t MeshRenderer::triangles_stored() const {
  return static_cast<std::int64_t>(impl_->host_tris.size());
}
std::int64_t MeshRenderer::bin_entries() const { return impl_->bin_entries; }

int MeshRenderer::launch_args(cl::Kernel& k) const {
  const Impl& m = *impl_;
  const cl_float4 bg{{scene_.background[0], scene_.background[1], scene_.background[2], 1.0f}};
  k.setArg(0, m.tris);
  k.setArg(1, m.attrs);
  k.setArg(2, m.list);
  k.setArg(3, m.first);
  k.setArg(4, static_cast<cl_int>(m.tiles.rows));
  k.setArg(5, static_cast<cl_int>(m.tiles.width));
  k.setArg(6, static_cast<cl_int>(m.tiles.height));
  k.setArg(7, static_cast<cl_int>(m.tiles.cols));
  k.setArg(8, m.pass_info);
  k.setArg(9, m.pattern);
  k.setArg(10, static_cast<cl_int>(m.pattern_size));
  k.setArg(11, m.texels);
  k.setArg(12, m.textures);
  k.setArg(13, bg);
  k.setArg(14, static_cast<cl_int>(region_.width));
  k.setArg(15, static_cast<cl_int>(region_.height));
  k.setArg(16, static_cast<cl_int>(region_.x));
  k.setArg(17, static_cast<cl_int>(region_.y));
  return 18;
}

namespace {
// Over the buffers' whole size whatever the region, as the 2D rasterizer's,
// rounded up to whole work-groups of `g` x `g` px: one bin (g = kMeshBin)
// or one culling tile (16) a work-group, so that a group's work-items walk
// one list (PoCL runs a group's work-items in lockstep, vectorised).
cl::NDRange global_range(const AccumConfig& c, int g) {
  const auto up = [g](int v) { return static_cast<std::size_t>((v + g - 1) / g * g); };
  return cl::NDRange(up(c.width), up(c.height));
}
cl::NDRange local_range(int g) { return cl::NDRange(static_cast<std::size_t>(g), static_cast<std::size_t>(g)); }
}  // namespace

void MeshRenderer::rasterize(int pass, const cl::Buffer& color) {
  if (pass < 0 || pass >= impl_->num_passes) throw std::out_of_range("MeshRenderer::rasterize: pass");
  const int next = launch_args(impl_->raster);
  impl_->raster.setArg(next, static_cast<cl_int>(pass));
  impl_->raster.setArg(next + 1, color);
  device_.queue().enqueueNDRangeKernel(impl_->raster, cl::NullRange, global_range(config_, kMeshBin),
                                       local_range(kMeshBin));
}

void MeshRenderer::fused(const FusedBinding& target) {
  const bool accum = target.kernel == FusedBinding::Kernel::Accum;
  cl::Kernel& k = accum ? impl_->fused : impl_->fused_tbuffer;
  int next = launch_args(k);
  k.setArg(next++, static_cast<cl_int>(impl_->num_passes));
  if (accum) k.setArg(next++, *target.accum);
  k.setArg(next++, *target.color);
  if (accum) k.setArg(next, target.return_scale);
  device_.queue().enqueueNDRangeKernel(k, cl::NullRange, global_range(config_, kMeshBin), local_range(kMeshBin));
}

TileBounds MeshRenderer::tile_bounds(std::int64_t frame, std::span<const Pass> passes) const {
  TileBounds tb;
  tb.tile_size = 16;
  tb.region = region_;
  const MeshTiles tiles = mesh_tiles(region_, 16, 16);
  tb.cols = tiles.cols;
  tb.rows = tiles.rows;
  const auto ntiles = static_cast<std::size_t>(tiles.count());
  bool one_offset = true;
  for (const Pass& p : passes)
    one_offset = one_offset && p.dx == passes[0].dx && p.dy == passes[0].dy && p.lu == passes[0].lu &&
                 p.lv == passes[0].lv;
  // A mesh's box at one pass: the given bounds, or its triangles' box.
  auto box_at = [&](int mesh, const PassView& view) {
    // The given boxes may stop at the frame's edge (mesh_screen_bounds
    // does): enough while every sample lies inside the frame, so not for a
    // pattern reaching half a pixel or more.
    if (info_.bounds && impl_->reach < 0.5) return info_.bounds(mesh, view);
    std::vector<ScreenTriangle> out;
    PipelineStats st;
    source_(mesh, view, out, st);
    Box b{kInf, kInf, -kInf, -kInf, false};
    for (const ScreenTriangle& t : out)
      for (const ScreenVertex& v : t.v) {
        b.x0 = std::min(b.x0, v.x / 256.0);
        b.x1 = std::max(b.x1, v.x / 256.0);
        b.y0 = std::min(b.y0, v.y / 256.0);
        b.y1 = std::max(b.y1, v.y / 256.0);
      }
    return b;
  };
  // The samples of a tile lie within reach (+ the snap) of its pixels'
  // centres; the box is widened by 1.5 px more, for boxes of whole pixels.
  const double margin = impl_->reach + 1.5;
  std::vector<std::vector<TileEntry>> hits(ntiles);
  std::vector<double> lo(ntiles), hi(ntiles);
  for (int k = 0; k < info_.meshes; ++k) {
    const bool still_mesh = !info_.camera_moves && !info_.moving[static_cast<std::size_t>(k)];
    std::fill(lo.begin(), lo.end(), kInf);
    std::fill(hi.begin(), hi.end(), -kInf);
    if (rolling_shutter_ != 0 && !still_mesh) {
      // Its rows see it at times between the passes': every tile may meet it.
      for (std::size_t t = 0; t < ntiles; ++t)
        for (const Pass& p : passes) {
          lo[t] = std::min(lo[t], p.t);
          hi[t] = std::max(hi[t], p.t);
        }
    }
    for (std::size_t i = 0; i < passes.size(); ++i) {
      const Pass& p = passes[i];
      if (i > 0 && still_mesh && one_offset) break;  // the same box at every pass
      if (rolling_shutter_ != 0 && !still_mesh) break;
      const Box b = box_at(k, PassView{static_cast<double>(frame) + p.t, p.dx, p.dy, p.lu, p.lv});
      double c0 = 0, c1 = tiles.cols - 1, r0 = 0, r1 = tiles.rows - 1;
      if (!b.unbounded) {
        if (!(b.x1 >= b.x0 && b.y1 >= b.y0)) continue;  // empty: outside the view
        c0 = std::floor((b.x0 - margin - 0.5 - region_.x) / 16);
        c1 = std::floor((b.x1 + margin - 0.5 - region_.x) / 16);
        r0 = std::floor((b.y0 - margin - 0.5 - region_.y) / 16);
        r1 = std::floor((b.y1 + margin - 0.5 - region_.y) / 16);
        if (c1 < 0 || r1 < 0 || c0 >= tiles.cols || r0 >= tiles.rows) continue;
        c0 = std::max(c0, 0.0);
        r0 = std::max(r0, 0.0);
        c1 = std::min(c1, tiles.cols - 1.0);
        r1 = std::min(r1, tiles.rows - 1.0);
      }
      for (int r = static_cast<int>(r0); r <= static_cast<int>(r1); ++r)
        for (int c = static_cast<int>(c0); c <= static_cast<int>(c1); ++c) {
          const auto t = static_cast<std::size_t>(r * tiles.cols + c);
          lo[t] = std::min(lo[t], still_mesh && one_offset ? -kInf : p.t);
          hi[t] = std::max(hi[t], still_mesh && one_offset ? kInf : p.t);
        }
    }
    for (std::size_t t = 0; t < ntiles; ++t)
      if (lo[t] <= hi[t]) hits[t].push_back({k, lo[t], hi[t]});
  }
  tb.first.assign(ntiles + 1, 0);
  tb.still.assign(ntiles, 0);
  for (std::size_t t = 0; t < ntiles; ++t) {
    bool moving = false;
    for (const TileEntry& e : hits[t]) {
      tb.entries.push_back(e);
      if (info_.camera_moves || info_.moving[static_cast<std::size_t>(e.object)]) moving = true;
    }
    tb.first[t + 1] = static_cast<std::int32_t>(tb.entries.size());
    const bool still = hits[t].empty() || (!moving && one_offset);
    tb.still[t] = still ? 1 : 0;
    (still ? tb.still_tiles : tb.active_tiles).push_back(static_cast<std::int32_t>(t));
  }
  // The bins already leave out what cannot reach a tile: the culled kernels
  // differ from the full render's only where tiles are still.
  tb.culls_nothing = tb.still_tiles.empty();
  return tb;
}

void MeshRenderer::set_tiles(const TileBounds& b) {
  if (b.region.x != region_.x || b.region.y != region_.y || b.region.width != region_.width ||
      b.region.height != region_.height || b.tile_size != 16)
    throw std::invalid_argument("MeshRenderer::set_tiles: the bounds cover another rectangle than region()");
  Impl& m = *impl_;
  upload_into(device_, m.still_flags, m.flags_cap, b.still);
  upload_into(device_, m.still, m.still_cap, b.still_tiles);
  upload_into(device_, m.active, m.active_cap, b.active_tiles);
  m.bounds_still = static_cast<int>(b.still_tiles.size());
  m.bounds_active = static_cast<int>(b.active_tiles.size());
  m.bounds_cols = b.cols;
}

TileSet MeshRenderer::still_tiles() const {
  return {&impl_->still, impl_->bounds_still, 16, impl_->bounds_cols};
}
TileSet MeshRenderer::active_tiles() const {
  return {&impl_->active, impl_->bounds_active, 16, impl_->bounds_cols};
}

void MeshRenderer::launch_tiles(cl::Kernel& k, int pass_or_count, const TileSet& tiles,
                                const cl::Buffer& target) {
  if (tiles.count == 0) return;
  if (tiles.tile_size != 16) throw std::invalid_argument("MeshRenderer: tiles of another size than 16");
  int next = launch_args(k);
  k.setArg(next++, static_cast<cl_int>(pass_or_count));
  k.setArg(next++, target);
  k.setArg(next++, *tiles.tiles);
  k.setArg(next, static_cast<cl_int>(tiles.cols));
  // A tile in four work-groups of one 8 x 8 bin each (kernels/mesh_raster.cl).
  static_assert(kMeshBin == 8, "mesh_tile_pixel's quarters are the bins");
  device_.queue().enqueueNDRangeKernel(k, cl::NullRange,
                                       cl::NDRange(8, 32 * static_cast<std::size_t>(tiles.count)),
                                       cl::NDRange(8, 8));
}

void MeshRenderer::rasterize_tiles(int pass, const TileSet& tiles, const cl::Buffer& color) {
  if (pass < 0 || pass >= impl_->num_passes) throw std::out_of_range("MeshRenderer::rasterize_tiles: pass");
  launch_tiles(impl_->raster_tiles, pass, tiles, color);
}

void MeshRenderer::accumulate_tiles(const TileSet& tiles, const cl::Buffer& accum) {
  launch_tiles(impl_->accum_tiles, impl_->num_passes, tiles, accum);
}

void MeshRenderer::take_stats(RenderStats& stats) {
  stats.triangles += untaken_.drawn;
  stats.culled_triangles += untaken_.culled;
  stats.clipped_triangles += untaken_.clipped;
  stats.degenerate_triangles += untaken_.degenerate;
  untaken_ = {};
}

void MeshRenderer::fused_tiles(const FusedBinding& target) {
  const bool accum = target.kernel == FusedBinding::Kernel::Accum;
  cl::Kernel& k = accum ? impl_->fused_tiles : impl_->fused_tbuffer_tiles;
  int next = launch_args(k);
  k.setArg(next++, static_cast<cl_int>(impl_->num_passes));
  if (accum) k.setArg(next++, *target.accum);
  k.setArg(next++, *target.color);
  if (accum) k.setArg(next++, target.return_scale);
  k.setArg(next++, impl_->still_flags);
  k.setArg(next, static_cast<cl_int>(impl_->bounds_cols));
  device_.queue().enqueueNDRangeKernel(k, cl::NullRange, global_range(config_, kMeshBin), local_range(kMeshBin));
}

}  // namespace accumcl
