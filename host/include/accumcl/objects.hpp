// Every object type a scene can hold, as one std::variant. Each type's
// description is its own header under accumcl/objects/ (see object.hpp for
// what a type provides).
#pragma once

#include "accumcl/objects/fence.hpp"
#include "accumcl/objects/image.hpp"
#include "accumcl/objects/polygon.hpp"
#include "accumcl/objects/star.hpp"
#include "accumcl/objects/wheel.hpp"

#include <cstddef>
#include <utility>
#include <variant>

namespace accumcl {

// In object_records.h id order.
using Shape = std::variant<Fence, Star, Wheel, Polygon, ImageObject>;

namespace detail {
template <std::size_t... I>
constexpr bool shape_ids_in_order(std::index_sequence<I...>) {
  return ((std::variant_alternative_t<I, Shape>::kTypeId == static_cast<int>(I)) && ...);
}
}  // namespace detail

// Each alternative's index is its type's id, and every id has one.
static_assert(detail::shape_ids_in_order(std::make_index_sequence<std::variant_size_v<Shape>>{}),
              "Shape's alternatives must be in ACCUMCL_OBJECT_TYPES' id order (index == kTypeId)");
static_assert(std::variant_size_v<Shape> == OBJ_COUNT, "one Shape alternative per ACCUMCL_OBJECT_TYPES line");

}  // namespace accumcl
