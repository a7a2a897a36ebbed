/* The triangle rasterizer of 3D scenes, the part the kernels
 * (kernels/mesh_raster.cl) and their C++ reference (host/src/mesh_raster.cpp)
 * share: one source, one arithmetic. Written in the subset of C that C++
 * (compiled with -ffp-contract=off) and OpenCL C (FP_CONTRACT OFF, built with
 * -cl-fp32-correctly-rounded-divide-sqrt) both compile, as exact_common.h is.
 * docs/render.md, "The triangle pipeline: rasterizer".
 *
 * Window coordinates are fixed point, 1/256 px, x right, y down from the
 * frame's top-left corner (accumcl/mesh_pipeline.hpp). A triangle arrives set
 * up by the host (make_mesh_tri, host/src/mesh_raster.cpp): positively
 * oriented (vertices 1 and 2 swapped where it was not), its three edge
 * functions E_i(X, Y) = a_i X + b_i Y + c_i, positive inside, exact in 64-bit
 * integers, and its fixed-point bounding box.
 *
 * A sample at (X, Y) (1/256 px) is inside when every E_i > 0, or E_i = 0 on
 * an edge that the fill rule includes: llvmpipe's, measured with Mesa 22.3.6
 * (a sample on a triangle's left or bottom edge in GL's window coordinates,
 * y up, is inside; on its right or top edge outside). In y-down coordinates
 * that is the left edge and the edge below the interior; `rule` holds bit i
 * for each included edge. Two triangles sharing an edge see it with opposite
 * directions, so exactly one of them includes it: a mesh covers every sample
 * once.
 */
#ifndef ACCUMCL_MESH_RASTER_H
#define ACCUMCL_MESH_RASTER_H

#ifdef __OPENCL_C_VERSION__
#define MR_FN inline
#define MR_GLOBAL __global
typedef long mr_long;
#else
#define MR_FN static inline
#define MR_GLOBAL
typedef long long mr_long;
#endif

/* One triangle as the kernels read it, in two records (88 bytes each; the
 * host static_asserts the layout): what every sample's test reads, and what
 * only the winner's colour reads (tris[i] and attrs[i] are one triangle). */
typedef struct MeshTri {
  mr_long c[3];                   /* edge constants (1/65536 px^2) */
  int a[3], b[3];                 /* edge slopes: E_i = a_i X + b_i Y + c_i */
  int xmin, ymin, xmax, ymax;     /* bounding box of the vertices, 1/256 px */
  float z[3];                     /* window depth */
  float inv_area;                 /* 1 / (float)(twice the area, 1/65536 px^2) */
  int rule;                       /* bit i: a sample on edge i is inside */
  float zmin;                     /* the least of z[], for the early depth reject */
} MeshTri;

typedef struct MeshAttr {
  float inv_w[3];                 /* 1 / w_clip */
  int texture;                    /* index into the texture table; -1: none */
  float color[12];                /* RGBA of vertex 0, 1, 2 */
  float uv[6];                    /* u, v of vertex 0, 1, 2 */
} MeshAttr;

/* A texture of the table: its first texel in the texel buffer (RGBA floats,
 * 4 per texel, row 0 the image's top row), its size and wrap modes (bit 0:
 * s clamps to the edge, bit 1: t clamps; else repeat). */
typedef struct MeshTexture {
  int offset, width, height, wrap;
} MeshTexture;

typedef struct MrColor {
  float r, g, b, a;
} MrColor;

/* A sample position (px, frame coordinates) snapped to 1/256 px, half to even. */
MR_FN int mr_snap(float v) { return (int)rint(v * 256.0f); }

/* Edge function i of t at (X, Y). */
MR_FN mr_long mr_edge(MR_GLOBAL const MeshTri* t, int i, int X, int Y) {
  return (mr_long)t->a[i] * (mr_long)X + (mr_long)t->b[i] * (mr_long)Y + t->c[i];
}

/* True when (X, Y) is inside t by the fill rule; e receives the edge functions. */
MR_FN int mr_inside(MR_GLOBAL const MeshTri* t, int X, int Y, mr_long* e) {
  if (X < t->xmin || X > t->xmax || Y < t->ymin || Y > t->ymax) return 0;
  const int rule = t->rule;
  for (int i = 0; i < 3; ++i) {
    e[i] = mr_edge(t, i, X, Y);
    if (e[i] < 0 || (e[i] == 0 && !((rule >> i) & 1))) return 0;
  }
  return 1;
}

/* Barycentric weight of vertex i (E_i over twice the area), float. */
MR_FN float mr_bary(MR_GLOBAL const MeshTri* t, mr_long e) { return (float)e * t->inv_area; }

/* Depth at the sample: window z interpolated linearly in the screen. */
MR_FN float mr_depth(MR_GLOBAL const MeshTri* t, const mr_long* e) {
  const float b0 = mr_bary(t, e[0]), b1 = mr_bary(t, e[1]), b2 = mr_bary(t, e[2]);
  return t->z[0] * b0 + t->z[1] * b1 + t->z[2] * b2;
}

/* Texel (i, j) of texture tex, wrapped or clamped, channel k. */
MR_FN float mr_texel(MR_GLOBAL const float* texels, MeshTexture tex, int i, int j, int k) {
  if (tex.wrap & 1) {
    i = i < 0 ? 0 : (i >= tex.width ? tex.width - 1 : i);
  } else {
    i %= tex.width;
    if (i < 0) i += tex.width;
  }
  if (tex.wrap & 2) {
    j = j < 0 ? 0 : (j >= tex.height ? tex.height - 1 : j);
  } else {
    j %= tex.height;
    if (j < 0) j += tex.height;
  }
  return texels[((mr_long)tex.offset + (mr_long)j * tex.width + i) * 4 + k];
}

/* A texture coordinate reduced before the texel lookup: its fraction for
 * repeat, clamped to [0, 1] for clamp-to-edge (which gives the texels that
 * clamping the indices would, without overflowing them); NaN becomes 0. */
MR_FN float mr_reduce(float u, int clamp) {
  if (!(u == u)) return 0.0f;
  if (clamp) return u < 0.0f ? 0.0f : (u > 1.0f ? 1.0f : u);
  const float f = u - floor(u);
  return f < 1.0f ? f : 0.0f;
}

/* GL_LINEAR at (u, v): the four texels around (u W - 1/2, v H - 1/2). */
MR_FN MrColor mr_bilinear(MR_GLOBAL const float* texels, MeshTexture tex, float u, float v) {
  const float s = mr_reduce(u, tex.wrap & 1) * (float)tex.width - 0.5f;
  const float r = mr_reduce(v, tex.wrap & 2) * (float)tex.height - 0.5f;
  const float fs = floor(s), fr = floor(r);
  const int i0 = (int)fs, j0 = (int)fr;
  const float as = s - fs, ar = r - fr;
  float out[4];
  for (int k = 0; k < 4; ++k) {
    const float t00 = mr_texel(texels, tex, i0, j0, k), t10 = mr_texel(texels, tex, i0 + 1, j0, k);
    const float t01 = mr_texel(texels, tex, i0, j0 + 1, k);
    const float t11 = mr_texel(texels, tex, i0 + 1, j0 + 1, k);
    const float top = t00 * (1.0f - as) + t10 * as;
    const float bottom = t01 * (1.0f - as) + t11 * as;
    out[k] = top * (1.0f - ar) + bottom * ar;
  }
  MrColor c;
  c.r = out[0];
  c.g = out[1];
  c.b = out[2];
  c.a = out[3];
  return c;
}

/* The colour of t at a sample whose edge functions are e: the vertex colours
 * and texture coordinates interpolated perspective-correctly (each weight
 * b_i / w_i over their sum), the colour times the texture (GL_MODULATE). */
MR_FN MrColor mr_shade(MR_GLOBAL const MeshTri* g, MR_GLOBAL const MeshAttr* t, const mr_long* e,
                       MR_GLOBAL const float* texels, MR_GLOBAL const MeshTexture* textures) {
  const float p0 = mr_bary(g, e[0]) * t->inv_w[0];
  const float p1 = mr_bary(g, e[1]) * t->inv_w[1];
  const float p2 = mr_bary(g, e[2]) * t->inv_w[2];
  const float sum = p0 + p1 + p2;
  const float w0 = p0 / sum, w1 = p1 / sum, w2 = p2 / sum;
  float c[4];
  for (int k = 0; k < 4; ++k)
    c[k] = t->color[k] * w0 + t->color[4 + k] * w1 + t->color[8 + k] * w2;
  if (t->texture >= 0) {
    const float u = t->uv[0] * w0 + t->uv[2] * w1 + t->uv[4] * w2;
    const float v = t->uv[1] * w0 + t->uv[3] * w1 + t->uv[5] * w2;
    const MrColor x = mr_bilinear(texels, textures[t->texture], u, v);
    c[0] = c[0] * x.r;
    c[1] = c[1] * x.g;
    c[2] = c[2] * x.b;
    c[3] = c[3] * x.a;
  }
  MrColor out;
  out.r = c[0];
  out.g = c[1];
  out.b = c[2];
  out.a = c[3];
  return out;
}

/* The triangle that a sample at (X, Y) sees among list[0 .. n) (indices into
 * tris, in submission order): the first of the nearest, by GL_LESS against a
 * depth that starts at 1 (far). -1 where none covers it; e receives the
 * winner's edge functions. */
MR_FN int mr_visible(MR_GLOBAL const MeshTri* tris, MR_GLOBAL const int* list, int n, int X, int Y,
                     mr_long* e) {
  float depth = 1.0f;
  int best = -1;
  mr_long f[3];
  for (int k = 0; k < n; ++k) {
    MR_GLOBAL const MeshTri* t = tris + list[k];
    /* A triangle whose vertices all lie at or beyond the depth so far cannot
     * pass: inside it every b_i >= 0 and their float sum is 1 within a few
     * ulp, so its z is at least zmin - 2^-20; 2^-16 of margin keeps the
     * reject exact (the same winner as without it). */
    if (t->zmin - 0x1p-16f >= depth) continue;
    if (!mr_inside(t, X, Y, f)) continue;
    const float z = mr_depth(t, f);
    if (z < depth) {
      depth = z;
      best = list[k];
      e[0] = f[0];
      e[1] = f[1];
      e[2] = f[2];
    }
  }
  return best;
}

/* Pixel (px, py)'s colour in one pass: the weighted sum over the spatial
 * pattern (4 floats per sample: dx, dy, weight, unused; px) of each sample's
 * colour, the background where no triangle covers it. list: the triangles
 * binned to the pixel's tile for the pass. */
MR_FN MrColor mr_pixel(MR_GLOBAL const MeshTri* tris, MR_GLOBAL const MeshAttr* attrs,
                       MR_GLOBAL const int* list, int n,
                       MR_GLOBAL const float* pattern, int pattern_size,
                       MR_GLOBAL const float* texels, MR_GLOBAL const MeshTexture* textures,
                       MrColor background, int px, int py) {
  const float cx = (float)px + 0.5f, cy = (float)py + 0.5f;
  MrColor sum;
  sum.r = sum.g = sum.b = sum.a = 0.0f;
  for (int j = 0; j < pattern_size; ++j) {
    const float w = pattern[4 * j + 2];
    const int X = mr_snap(cx + pattern[4 * j]), Y = mr_snap(cy + pattern[4 * j + 1]);
    mr_long e[3];
    const int best = mr_visible(tris, list, n, X, Y, e);
    const MrColor c = best < 0 ? background : mr_shade(tris + best, attrs + best, e, texels, textures);
    sum.r += w * c.r;
    sum.g += w * c.g;
    sum.b += w * c.b;
    sum.a += w * c.a;
  }
  return sum;
}

#endif
