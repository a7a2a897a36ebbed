// Render options for the suites that compare two ways of rendering the same
// frames (culled against --full, tiled against untiled): a schedule of N
// passes of `filter`, seed 9, 4 spatial samples per pixel.
#pragma once

#include "accumcl/filter.hpp"
#include "accumcl/renderer.hpp"
#include "accumcl/schedule.hpp"

namespace accumcl::testing {

inline RenderOptions pass_options(const char* filter, int n, Weighting w = Weighting::Importance,
                                  PointSet p = PointSet::Jitter) {
  RenderOptions o;
  o.filter = parse_filter(filter);
  o.schedule.samples = n;
  o.schedule.weighting = w;
  o.schedule.points = p;
  o.schedule.seed = 9;
  o.spatial_samples = 4;
  return o;
}

}  // namespace accumcl::testing
