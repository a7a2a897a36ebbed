// Every object type a scene can hold, as one std::variant. Each type's
// description is its own header under accumcl/objects/ (see object.hpp for
// what a type provides).
#pragma once

#include "accumcl/objects/fence.hpp"
#include "accumcl/objects/polygon.hpp"
#include "accumcl/objects/sprite.hpp"
#include "accumcl/objects/star.hpp"
#include "accumcl/objects/wheel.hpp"

#include <variant>

namespace accumcl {

// In object_records.h id order.
using Shape = std::variant<Fence, Star, Wheel, Polygon, Sprite>;

}  // namespace accumcl
