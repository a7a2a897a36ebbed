// The record layout of accumcl/object_records.h, checked where C++ compiles
// it: every block's size must match its *_FLOATS count, every block must fit
// the union, and the record must be RECORD_FLOATS floats with the block after
// the type and colour. A field added to a block without its count fails here
// (tests/objects/ checks that it does).
#pragma once

#include "accumcl/object_records.h"

#include <cstddef>
#include <cstdint>

namespace accumcl::objects {

static_assert(sizeof(float) == 4 && sizeof(int) == 4, "records hold 32-bit floats and ints");

#define ACCUMCL_CHECK_BLOCK(id, name, Record, FLOATS)                                 \
  static_assert(sizeof(Record) == (FLOATS) * sizeof(float),                          \
                #Record " changed: update its " #FLOATS " in object_records.h");     \
  static_assert((FLOATS) <= OBJECT_BLOCK_FLOATS, #Record " does not fit the block");
ACCUMCL_OBJECT_TYPES(ACCUMCL_CHECK_BLOCK)
#undef ACCUMCL_CHECK_BLOCK

static_assert(offsetof(ObjectRecord, type) == 0);
static_assert(offsetof(ObjectRecord, color) == 4);
static_assert(offsetof(ObjectRecord, u) == 16);
static_assert(sizeof(ObjectRecord) == RECORD_FLOATS * sizeof(float));
static_assert(offsetof(PolygonRecord, first_point) == 4 * sizeof(float));
static_assert(offsetof(ImageRecord, first_texel) == 6 * sizeof(float));
static_assert(sizeof(TileRecord) == 4 * sizeof(float));
static_assert(sizeof(MotionRecord) == MOTION_RECORD_FLOATS * sizeof(float));

}  // namespace accumcl::objects
