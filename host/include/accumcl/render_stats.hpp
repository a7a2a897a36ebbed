// What rendering cost: one band of a frame, one frame (an integrator's
// last_stats()), the frames of a render (render_frames) or of every rank of
// an MPI job. One type for all of them: merge() adds one to another, so the
// minima, maxima, means and the capped tiles' box are combined in one place.
#pragma once

#include <cstdint>

namespace accumcl {

// The pixels [x0, x1) x [y0, y1); empty when it has no pixel.
struct PixelBox {
  std::int64_t x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool empty() const { return x1 <= x0 || y1 <= y0; }
  // Grows to the smallest box that holds both (an empty box adds nothing).
  void add(const PixelBox& b);
};

// --samples auto (accumcl/adaptive.hpp): what the tiles took.
struct TilePassStats {
  int tiles = 0;                  // tiles of a frame; 0: no adaptive frame
  std::int64_t frames = 0;        // frames these figures cover
  std::int64_t min = 0, max = 0;  // passes of the cheapest and the dearest tile
  double mean = 0;                // passes over a frame's tiles, averaged over the frames
  // Tiles stopped by --max-samples above the tolerance, their pixels, the
  // frames that had any, and the box that holds them all.
  std::int64_t capped_tiles = 0, capped_pixels = 0, capped_frames = 0;
  PixelBox capped;
  // --samples auto's choice, tiles summed over frames: integrated exactly,
  // refined by passes, drawn once (still); min, max and mean above are the
  // passes of the tiles that took passes (still ones included).
  std::int64_t exact_tiles = 0, pass_tiles = 0, still_tiles = 0;
  std::int64_t passes_only = 0;  // frames without exact integration at hand
  void merge(const TilePassStats& o);
};

struct RenderStats {
  std::int64_t frames = 0;   // rendered
  std::int64_t skipped = 0;  // left out (--skip-existing)
  std::int64_t passes = 0;   // passes drawn, summed over frames
  // Pixels rasterized, summed over passes and frames (each point-samples the
  // spatial pattern): width * height * passes a frame for a full render,
  // less when culling.
  std::int64_t pixel_passes = 0;
  // Wall time, set by whoever timed the work (merge() leaves it alone: parts
  // may have run one after another or side by side).
  double seconds = 0;
  // Exact integration: segments summed over the spatial samples integrated,
  // those samples, and the most segments of one sample.
  double events = 0, event_samples = 0;
  std::int64_t max_events = 0;
  TilePassStats tiles;
  // 3D scenes: the triangle pipeline's counts, summed over passes and frames
  // (accumcl/mesh_pipeline.hpp's PipelineStats): triangles drawn, culled by
  // cull / front_face, wholly outside the view, and skipped as degenerate
  // (zero area after snapping, or non-finite). A frame in bands counts its
  // triangles once.
  std::int64_t triangles = 0, culled_triangles = 0, clipped_triangles = 0, degenerate_triangles = 0;

  // Segments per spatial sample, on average (0 without exact integration).
  double mean_events() const { return event_samples > 0 ? events / event_samples : 0.0; }
  // Adds `o` (other frames, or the same job's frames on another rank).
  void merge(const RenderStats& o);
  // Adds `band`, another band of rows of the same frame: its pixels and
  // events add up, its passes and its frame are this frame's.
  void merge_band(const RenderStats& band);
};

}  // namespace accumcl
