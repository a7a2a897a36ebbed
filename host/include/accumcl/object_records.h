/* The object records: what the host writes for each object and pass, and
 * what the rasterizer kernel reads. Written in the subset of C that both C++
 * (host/src/objects/, which static_asserts every size and offset) and OpenCL C
 * (kernels/objects/, embedded with the kernels) compile, so the layout is
 * defined once.
 *
 * One record per object and pass: the type id, the colour, then the type's
 * own block, holding the object's state at the pass's time (positions,
 * angles and fence phases reduced on the host in double precision and
 * rounded once). Adding a field to a block means updating its *_FLOATS count
 * below; the host build fails until it matches.
 *
 * A new object type: its line in ACCUMCL_OBJECT_TYPES and its block here (the
 * union's member comes from the list), kernels/objects/NAME.cl with NAME_shade(), kernels/exact/NAME.h,
 * and its host description host/include/accumcl/objects/NAME.hpp +
 * host/src/objects/NAME.cpp (docs/architecture.md, "A new object type").
 */
#ifndef ACCUMCL_OBJECT_RECORDS_H
#define ACCUMCL_OBJECT_RECORDS_H

/* X(id, name, Record, FLOATS): every object type, in id order, with its
 * record block and the block's size in floats. */
#define ACCUMCL_OBJECT_TYPES(X)                            \
  X(0, fence, FenceRecord, FENCE_RECORD_FLOATS)            \
  X(1, star, StarRecord, STAR_RECORD_FLOATS)               \
  X(2, wheel, WheelRecord, WHEEL_RECORD_FLOATS)            \
  X(3, polygon, PolygonRecord, POLYGON_RECORD_FLOATS)      \
  X(4, image, ImageRecord, IMAGE_RECORD_FLOATS)

#define ACCUMCL_OBJECT_ID(id, name, ...) OBJ_##name = id,
enum ObjectTypeId { ACCUMCL_OBJECT_TYPES(ACCUMCL_OBJECT_ID) OBJ_COUNT };
#undef ACCUMCL_OBJECT_ID

/* fence: slats of slat_width every `period` along the normal (cos_a, sin_a);
 * phase: the left-edge offset reduced into [0, period). */
#define FENCE_RECORD_FLOATS 6
typedef struct FenceRecord {
  float cos_a, sin_a, phase, period, slat_width, inv_period;
} FenceRecord;

/* star: `spokes` coloured sectors inside sqrt(radius2) about (cx, cy); angle
 * in turns, reduced into [0, 1). */
#define STAR_RECORD_FLOATS 5
typedef struct StarRecord {
  float cx, cy, angle, radius2, spokes;
} StarRecord;

/* wheel: rim from rim_inner to radius, hub inside hub_radius, spokes of
 * half-width half_spoke; angle in turns, reduced into [0, 1). */
#define WHEEL_RECORD_FLOATS 8
typedef struct WheelRecord {
  float cx, cy, angle, radius, spokes, half_spoke, rim_inner, hub_radius;
} WheelRecord;

/* polygon: num_points vertices from first_point of the points buffer, in the
 * local frame of the centre (cx, cy) turned by (cos_a, sin_a); the local
 * bounding box, widened by one float step. */
#define POLYGON_RECORD_FLOATS 10
typedef struct PolygonRecord {
  float cx, cy, cos_a, sin_a;
  int first_point;
  float num_points;
  float min_x, min_y, max_x, max_y;
} PolygonRecord;

/* image: width x height texels of `channels` floats from first_texel of the
 * texel buffer, centred on (cx, cy), turned by (cos_a, sin_a). */
#define IMAGE_RECORD_FLOATS 8
typedef struct ImageRecord {
  float cx, cy, cos_a, sin_a, width, height;
  int first_texel;
  float channels;
} ImageRecord;

#define OBJECT_BLOCK_FLOATS 12
#define RECORD_FLOATS 16
/* The union holds each type's block under its name (u.fence, u.star, ...),
 * one member per line of ACCUMCL_OBJECT_TYPES. */
#define ACCUMCL_OBJECT_MEMBER(id, name, Record, FLOATS) Record name;
typedef struct ObjectRecord {
  int type; /* an ObjectTypeId */
  float color[3];
  union {
    ACCUMCL_OBJECT_TYPES(ACCUMCL_OBJECT_MEMBER)
    float block[OBJECT_BLOCK_FLOATS];
  } u;
} ObjectRecord;
#undef ACCUMCL_OBJECT_MEMBER

/* Tile culling (accumcl/tile_bounds.hpp, kernels/raster.cl): one record per
 * object that can touch a tile, in painter's order; the rasterizer evaluates
 * the object at a pass whose time (fp32, frames from the frame's centre) lies
 * in [t_lo, t_hi], bounds rounded outward from the host's double ones. */
typedef struct TileRecord {
  int object; /* index of the object's record within the pass */
  float t_lo, t_hi;
  int unused;
} TileRecord;

/* Rolling shutter (kernels/raster.cl built with -DROLLING_SHUTTER): beside
 * each object's record of a pass, its motion at the pass's time, in the same
 * order, so that the kernel moves the record to a row's own time, dt frames
 * after the pass's (NAME_advance in kernels/objects/NAME.cl):
 * position + vel dt + acc dt^2 / 2, angle + omega dt + alpha dt^2 / 2. The
 * record itself stays the host's double-precision state at the pass time;
 * only the small per-row change is computed in fp32. */
#define MOTION_RECORD_FLOATS 8
typedef struct MotionRecord {
  float vel[2]; /* px/frame at the pass's time */
  float acc[2]; /* px/frame^2 */
  float omega;  /* turns/frame at the pass's time */
  float alpha;  /* turns/frame^2 */
  float pos[2]; /* the reference point at the pass's time (a turning fence's phase needs it) */
} MotionRecord;

/* Exact integration (kernels/exact.cl, host/src/exact.cpp): one record per
 * object holding its motion itself, in double precision, rather than its
 * state at one time. Compiled only where doubles are (C++, or OpenCL C with
 * cl_khr_fp64 enabled before this header). */
#if defined(__cplusplus) || defined(cl_khr_fp64)
#define EXACT_PARAMS 6
typedef struct ExactObject {
  int type;    /* an ObjectTypeId */
  int first;   /* polygon: first point (x, y pairs); image: first texel */
  int count;   /* polygon: points; image: channels */
  int spokes;  /* star, wheel */
  double color[3];
  /* position(t) = pos + vel t + acc t^2 / 2, angle(t) = angle + omega t + alpha t^2 / 2
   * (turns), t in absolute frames */
  double pos[2], vel[2], acc[2];
  double angle, omega, alpha;
  double cos0, sin0; /* cos and sin of 2 pi angle: the angle at all times when omega = alpha = 0 */
  /* fence: period, duty; star: radius; wheel: radius, half spoke width, rim
   * inner radius, hub radius; image: width, height */
  double param[EXACT_PARAMS];
  /* no point farther than this from the reference point (pos) is ever
   * covered, at any angle; EXACT_NONE (1e300) for a type that covers the
   * whole plane */
  double reach;
} ExactObject;
#endif

#endif
