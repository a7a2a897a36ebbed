// Small helpers shared by the object descriptions in this folder.
#pragma once

#include "accumcl/object_records.h"

#include <array>
#include <cmath>
#include <numbers>

namespace accumcl::objects {

inline constexpr double kTwoPi = 2.0 * std::numbers::pi;

inline double frac(double v) { return v - std::floor(v); }

inline bool grey(const std::array<float, 3>& c) { return c[0] == c[1] && c[1] == c[2]; }

}  // namespace accumcl::objects
