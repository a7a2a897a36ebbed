#include "accumcl/render_stats.hpp"

#include <algorithm>

namespace accumcl {

void PixelBox::add(const PixelBox& b) {
  if (b.empty()) return;
  if (empty()) {
    *this = b;
    return;
  }
  x0 = std::min(x0, b.x0);
  y0 = std::min(y0, b.y0);
  x1 = std::max(x1, b.x1);
  y1 = std::max(y1, b.y1);
}

void TilePassStats::merge(const TilePassStats& o) {
  if (o.frames == 0) return;
  if (frames == 0) {
    *this = o;
    return;
  }
  min = std::min(min, o.min);
  max = std::max(max, o.max);
  mean = (mean * double(frames) + o.mean * double(o.frames)) / double(frames + o.frames);
  frames += o.frames;
  tiles = std::max(tiles, o.tiles);
  capped_tiles += o.capped_tiles;
  capped_pixels += o.capped_pixels;
  capped_frames += o.capped_frames;
  capped.add(o.capped);
  exact_tiles += o.exact_tiles;
  pass_tiles += o.pass_tiles;
  still_tiles += o.still_tiles;
  passes_only += o.passes_only;
}

void RenderStats::merge(const RenderStats& o) {
  frames += o.frames;
  skipped += o.skipped;
  passes += o.passes;
  pixel_passes += o.pixel_passes;
  events += o.events;
  event_samples += o.event_samples;
  max_events = std::max(max_events, o.max_events);
  tiles.merge(o.tiles);
  triangles += o.triangles;
  culled_triangles += o.culled_triangles;
  clipped_triangles += o.clipped_triangles;
  degenerate_triangles += o.degenerate_triangles;
}

void RenderStats::merge_band(const RenderStats& band) {
  const std::int64_t f = frames, p = passes;
  const RenderStats before = *this;
  merge(band);
  frames = std::max(f, band.frames);
  passes = std::max(p, band.passes);
  // Every band draws the frame's triangles: counted once.
  triangles = std::max(before.triangles, band.triangles);
  culled_triangles = std::max(before.culled_triangles, band.culled_triangles);
  clipped_triangles = std::max(before.clipped_triangles, band.clipped_triangles);
  degenerate_triangles = std::max(before.degenerate_triangles, band.degenerate_triangles);
}

}  // namespace accumcl
