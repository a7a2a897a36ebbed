// The lean of a vertical slat sliding sideways under a rolling shutter, for
// the suites that render one (tests/test_exact.cpp, tests/test_render.cpp):
// each row's centroid of the slat against where geometry puts its centre,
// centre + v (frame + D((y + 1/2)/H - 1/2)) under a symmetric shutter.
#pragma once

#include <algorithm>
#include <cmath>

namespace accumcl::testing {

struct Lean {
  double worst = 0;  // px: the largest distance of a row's centroid from where it should be
  double lean = 0;   // px: the fitted slope of the centroids times the height (v D, ideally)
};

// value(x, y): the rendered slat's value at pixel (x, y) of a width x height
// image; centre: the slat's centre at time 0 (px), v its speed (px/frame).
template <class Value>
Lean measure_lean(int width, int height, Value value, double centre, double v, double frame,
                  double D) {
  Lean l;
  double sy = 0, sc = 0, syy = 0, syc = 0;
  for (int y = 0; y < height; ++y) {
    double m0 = 0, m1 = 0;
    for (int x = 0; x < width; ++x) {
      const double c = value(x, y);
      m0 += c, m1 += c * (x + 0.5);
    }
    const double centroid = m1 / m0;
    const double want = centre + v * (frame + D * ((y + 0.5) / height - 0.5));
    l.worst = std::max(l.worst, std::fabs(centroid - want));
    sy += y, sc += centroid, syy += double(y) * y, syc += y * centroid;
  }
  const double n = height;
  l.lean = (n * syc - sy * sc) / (n * syy - sy * sy) * height;
  return l;
}

}  // namespace accumcl::testing
