// The triangle pipeline's host stage: docs/render.md, "The triangle
// pipeline: host stage". Every vertex is transformed (and lit) once per
// primitive per pass into a per-thread workspace; triangles are then
// assembled from it, clipped only where a vertex needs it, culled and
// snapped. Nothing here allocates per triangle.
#include "accumcl/mesh_pipeline.hpp"

#include "mesh_lighting.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_map>

namespace accumcl {
namespace {

constexpr double kPi = 3.14159265358979323846;

// The guard band: clipped polygons' vertices lie within kGuard px of the
// window origin in x and y, so 256 * kGuard = 2^28 and every snapped
// coordinate, and every difference of two (< 2^29), fits an int32; an edge
// function's products (< 2^58) fit an int64 with room for their sum. The
// planes lie about a million pixels off any frame, so they cut no sample of
// one.
constexpr double kGuard = 1 << 20;

// Outcodes of a clip-space vertex.
enum : std::uint32_t {
  kNear = 1u << 0,    // z < -w
  kFar = 1u << 1,     // z > w
  kGuardL = 1u << 2,  // x_w < -kGuard
  kGuardR = 1u << 3,  // x_w > kGuard
  kGuardT = 1u << 4,  // y_w < -kGuard (y down)
  kGuardB = 1u << 5,  // y_w > kGuard
  // Beyond the frame by more than the pass's reach (PassView::reach):
  kLeft = 1u << 6,    // x_w < -reach
  kRight = 1u << 7,   // x_w > width + reach
  kBottom = 1u << 8,  // y_w > height + reach (the image's bottom)
  kTop = 1u << 9,     // y_w < -reach
  kNonFinite = 1u << 10,
};
constexpr std::uint32_t kClipPlanes = kNear | kFar | kGuardL | kGuardR | kGuardT | kGuardB;
constexpr std::uint32_t kOutside = kClipPlanes | kLeft | kRight | kBottom | kTop;

using Color = std::array<float, 4>;

// A vertex in clip space with what is interpolated across a clipped edge.
struct ClipVertex {
  double x, y, z, w;
  Color front, back;
  std::array<float, 2> uv;
};

// Signed distances to the clip planes (inside >= 0), in kClipPlanes' bit
// order, for a window of width W and height H.
struct Planes {
  double gl_x, gr_x, gt_y, gb_y;  // the guard planes' coefficients of w
  bool reach_finite;
  double view_x, view_y;  // |x| <= view_x w, |y| <= view_y w: the frame and its reach

  Planes(int width, int height, double reach) {
    // One snapping step more: a vertex that close may snap onto a sample.
    reach_finite = std::isfinite(reach);
    const double r = reach_finite ? std::max(reach, 0.0) + 1.0 / kSubpixelOne : 0;
    view_x = 1 + 2 * r / width;
    view_y = 1 + 2 * r / height;
    // x_w = (x/w + 1) / 2 * W >= -G  <=>  x + (2G/W + 1) w >= 0, and so on.
    gl_x = 2 * kGuard / width + 1;
    gr_x = 2 * kGuard / width - 1;
    // y_w = (1 - y/w) / 2 * H: y_w >= -G <=> (1 + 2G/H) w - y >= 0;
    // y_w <= G <=> y - (1 - 2G/H) w >= 0.
    gt_y = 1 + 2 * kGuard / height;
    gb_y = 1 - 2 * kGuard / height;
  }
  double distance(int plane, const ClipVertex& v) const {
    switch (plane) {
      case 0: return v.z + v.w;
      case 1: return v.w - v.z;
      case 2: return v.x + gl_x * v.w;
      case 3: return gr_x * v.w - v.x;
      case 4: return gt_y * v.w - v.y;
      default: return v.y - gb_y * v.w;
    }
  }
  std::uint32_t outcode(double x, double y, double z, double w) const {
    if (!(std::isfinite(x) && std::isfinite(y) && std::isfinite(z) && std::isfinite(w)))
      return kNonFinite;
    std::uint32_t c = 0;
    if (z < -w) c |= kNear;
    if (z > w) c |= kFar;
    if (x + gl_x * w < 0) c |= kGuardL;
    if (gr_x * w - x < 0) c |= kGuardR;
    if (gt_y * w - y < 0) c |= kGuardT;
    if (y - gb_y * w < 0) c |= kGuardB;
    if (reach_finite) {
      if (x < -view_x * w) c |= kLeft;
      if (x > view_x * w) c |= kRight;
      if (y < -view_y * w) c |= kBottom;
      if (y > view_y * w) c |= kTop;
    }
    return c;
  }
};

// A vertex in window space: the snapped position and the unsnapped one.
struct WindowVertex {
  double xw, yw;
  ScreenVertex s;
};

// Round half to even (the default rounding mode), as llvmpipe's lrintf.
std::int32_t snap(double window) { return static_cast<std::int32_t>(std::nearbyint(window * kSubpixelOne)); }

float clamp_depth(double z) { return z > 0 ? (z < 1 ? static_cast<float>(z) : 1.0f) : 0.0f; }

// Clip space to window space (a vertex inside every clip plane).
void to_window(double x, double y, double z, double w, int width, int height, WindowVertex& out) {
  const double inv = 1 / w;
  out.xw = (x * inv + 1) * 0.5 * width;
  out.yw = (1 - y * inv) * 0.5 * height;
  out.s.x = snap(out.xw);
  out.s.y = snap(out.yw);
  out.s.z = clamp_depth((z * inv + 1) * 0.5);
  out.s.inv_w = static_cast<float>(inv);
}

// Twice the signed area in GL's window orientation (y up): our y points
// down, so the image's cross product changes sign. Positive: counter-
// clockwise as GL sees it.
std::int64_t gl_area(const ScreenVertex& a, const ScreenVertex& b, const ScreenVertex& c) {
  const std::int64_t ex = std::int64_t{b.x} - a.x, ey = std::int64_t{b.y} - a.y;
  const std::int64_t fx = std::int64_t{c.x} - a.x, fy = std::int64_t{c.y} - a.y;
  return -(ex * fy - fx * ey);
}

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
Vec3 normalized(const Vec3& v) {
  const double len = std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  if (!(len > 0)) return {0, 0, 0};
  return {v[0] / len, v[1] / len, v[2] / len};
}

// The normal matrix up to a positive factor: the cofactors of the
// modelview's upper 3 x 3 (det * its inverse transpose), with det's sign
// taken out. Normals are normalised after it (GL_NORMALIZE).
std::array<double, 9> normal_matrix(const Mat4& mv) {
  auto a = [&](int r, int c) { return mv.at(r, c); };
  std::array<double, 9> n{};  // row-major
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      const int r1 = (r + 1) % 3, r2 = (r + 2) % 3, c1 = (c + 1) % 3, c2 = (c + 2) % 3;
      n[r * 3 + c] = a(r1, c1) * a(r2, c2) - a(r1, c2) * a(r2, c1);
    }
  const double det = a(0, 0) * n[0] + a(0, 1) * n[1] + a(0, 2) * n[2];
  if (det < 0)
    for (double& v : n) v = -v;
  return n;
}

Mat4 frustum(double l, double r, double b, double t, double n, double f) {
  Mat4 m;
  m.m.fill(0);
  m.at(0, 0) = 2 * n / (r - l);
  m.at(0, 2) = (r + l) / (r - l);
  m.at(1, 1) = 2 * n / (t - b);
  m.at(1, 2) = (t + b) / (t - b);
  // An infinite far plane (a glTF camera without zfar): the limit f -> inf.
  m.at(2, 2) = std::isinf(f) ? -1 : -(f + n) / (f - n);
  m.at(2, 3) = std::isinf(f) ? -2 * n : -2 * f * n / (f - n);
  m.at(3, 2) = -1;
  return m;
}

Mat4 ortho(double l, double r, double b, double t, double n, double f) {
  Mat4 m;
  m.at(0, 0) = 2 / (r - l);
  m.at(0, 3) = -(r + l) / (r - l);
  m.at(1, 1) = 2 / (t - b);
  m.at(1, 3) = -(t + b) / (t - b);
  m.at(2, 2) = -2 / (f - n);
  m.at(2, 3) = -(f + n) / (f - n);
  return m;
}

// Per-thread scratch of one primitive's vertices, reused across calls.
struct Workspace {
  std::vector<std::array<double, 4>> clip;
  std::vector<std::uint32_t> code;
  std::vector<WindowVertex> window;
  std::vector<Color> front, back;
  // Lit primitives: eye-space positions and (with normals) unit normals;
  // a vertex is lit when a triangle that is drawn first needs it (bit 0:
  // front colour done, bit 1: back colour done), so vertices only culled
  // or clipped triangles use are never lit.
  std::vector<Vec3> eye, normal;
  std::vector<std::uint8_t> done;
};

Workspace& workspace() {
  thread_local Workspace w;
  return w;
}

// Room for `more` triangles, growing geometrically (callers append mesh by
// mesh).
void reserve_more(std::vector<ScreenTriangle>& out, std::size_t more) {
  const std::size_t need = out.size() + more;
  if (need > out.capacity()) out.reserve(std::max(need, 2 * out.capacity()));
}

std::size_t triangles_of(const MeshObject& mesh) {
  std::size_t n = 0;
  for (const Primitive& p : mesh.primitives)
    if (p.data) n += p.data->triangles.size();
  return n;
}

// The texture table's index of each primitive's texture (order first met).
struct TextureIndex {
  std::unordered_map<const Texture*, std::int32_t> index;
  std::vector<const Texture*> table;

  explicit TextureIndex(const World& world) {
    for (const MeshObject& mesh : world.meshes)
      for (const Primitive& p : mesh.primitives)
        if (p.texture && index.emplace(p.texture.get(), static_cast<std::int32_t>(table.size())).second)
          table.push_back(p.texture.get());
  }
  std::int32_t of(const Primitive& p) const {
    return p.texture ? index.at(p.texture.get()) : -1;
  }
};

// Draws one mesh at one pass with projection P and view V.
class MeshStage {
 public:
  MeshStage(const World& world, int mesh, int width, int height, const PassView& view,
            const Mat4& projection, const Mat4& eye, const TextureIndex& textures,
            std::vector<ScreenTriangle>& out, PipelineStats& stats)
      : world_(world), object_(world.meshes[mesh]), mesh_(mesh), width_(width),
        height_(height), time_(view.time), projection_(projection), view_(eye),
        textures_(textures), planes_(width, height, view.reach), out_(out), stats_(stats) {}

  void run() {
    for (std::size_t p = 0; p < object_.primitives.size(); ++p) primitive(static_cast<int>(p));
  }

 private:
  void primitive(int p);
  void triangle(const std::array<std::uint32_t, 3>& t);
  // The corners' colours of the sides wanted (flat: the provoking vertex's
  // on every corner).
  struct Corners {
    std::array<Color, 3> face_front, face_back;  // lit with the face normal
    std::array<const Color*, 3> front, back;
  };
  void corner_colors(const std::array<int, 3>& idx, bool want_front, bool want_back, Corners& c);
  void clipped_triangle(const std::array<int, 3>& idx, const std::array<const Color*, 3>& front,
                        const std::array<const Color*, 3>& back, std::uint32_t planes);
  bool cull(bool front) const {
    switch (object_.cull) {
      case FaceCull::None: return false;
      case FaceCull::Back: return !front;
      case FaceCull::Front: return front;
      case FaceCull::FrontAndBack: return true;
    }
    return false;
  }
  // Emits triangle (a, b, c), its colours set.
  void emit(const ScreenVertex& a, const ScreenVertex& b, const ScreenVertex& c) {
    ScreenTriangle& t = out_.emplace_back();
    t.v = {a, b, c};
    t.texture = texture_;
    t.mesh = mesh_;
    ++stats_.drawn;
  }

  const World& world_;
  const MeshObject& object_;
  int mesh_, width_, height_;
  double time_;
  const Mat4& projection_;
  const Mat4& view_;
  const TextureIndex& textures_;
  Planes planes_;
  std::vector<ScreenTriangle>& out_;
  PipelineStats& stats_;

  // The primitive being drawn.
  const MeshData* data_ = nullptr;
  const Primitive* prim_ = nullptr;
  std::int32_t texture_ = -1;
  bool two_side_ = false;  // back faces take the back colours
  bool face_lit_ = false;  // lit without normals: lit per corner with the face normal
  detail::Lighting lighting_;
};

void MeshStage::primitive(int p) {
  const Primitive& prim = object_.primitives[p];
  if (!prim.data) return;
  const MeshData& d = *prim.data;
  data_ = &d;
  prim_ = &prim;
  texture_ = textures_.of(prim);
  const Mat4 model = object_.model_at(p, time_, world_.fps);
  const Mat4 mv = view_ * model;
  const Mat4 pmv = projection_ * mv;
  const std::size_t n = d.positions.size();
  Workspace& ws = workspace();
  ws.clip.resize(n);
  ws.code.resize(n);
  ws.window.resize(n);
  ws.front.resize(n);
  two_side_ = prim.lit && world_.light_model.two_side;
  face_lit_ = prim.lit && d.normals.size() != n;
  if (two_side_) ws.back.resize(n);
  if (prim.lit) {
    ws.eye.resize(n);
    ws.done.assign(n, 0);
    if (!face_lit_) ws.normal.resize(n);
  }
  if (prim.lit) lighting_ = detail::prepare_lighting(world_, prim.material, view_);
  const auto nm = normal_matrix(mv);
  const bool has_colors = d.colors.size() == n;

  for (std::size_t i = 0; i < n; ++i) {
    const auto& q = d.positions[i];
    const double px = q[0], py = q[1], pz = q[2];
    auto& c = ws.clip[i];
    for (int r = 0; r < 4; ++r)
      c[r] = pmv.at(r, 0) * px + pmv.at(r, 1) * py + pmv.at(r, 2) * pz + pmv.at(r, 3);
    const std::uint32_t code = planes_.outcode(c[0], c[1], c[2], c[3]);
    ws.code[i] = code;
    if ((code & (kClipPlanes | kNonFinite)) == 0)
      to_window(c[0], c[1], c[2], c[3], width_, height_, ws.window[i]);
    if (!prim.lit) {
      Color col = prim.color;
      if (has_colors)
        for (int k = 0; k < 4; ++k) col[k] *= d.colors[i][k];
      ws.front[i] = col;
      continue;
    }
    const Vec3 e{mv.at(0, 0) * px + mv.at(0, 1) * py + mv.at(0, 2) * pz + mv.at(0, 3),
                 mv.at(1, 0) * px + mv.at(1, 1) * py + mv.at(1, 2) * pz + mv.at(1, 3),
                 mv.at(2, 0) * px + mv.at(2, 1) * py + mv.at(2, 2) * pz + mv.at(2, 3)};
    ws.eye[i] = e;
    if (face_lit_) continue;
    const auto& on = d.normals[i];
    ws.normal[i] = normalized({nm[0] * on[0] + nm[1] * on[1] + nm[2] * on[2],
                               nm[3] * on[0] + nm[4] * on[1] + nm[5] * on[2],
                               nm[6] * on[0] + nm[7] * on[1] + nm[8] * on[2]});
  }

  stats_.submitted += static_cast<std::int64_t>(d.triangles.size());
  for (const auto& t : d.triangles) triangle(t);
}

void MeshStage::triangle(const std::array<std::uint32_t, 3>& t) {
  Workspace& ws = workspace();
  const std::size_t n = ws.code.size();
  if (t[0] >= n || t[1] >= n || t[2] >= n) {  // the loader refuses these; never read past
    ++stats_.degenerate;
    return;
  }
  const std::array<int, 3> idx{static_cast<int>(t[0]), static_cast<int>(t[1]),
                               static_cast<int>(t[2])};
  const std::uint32_t c0 = ws.code[idx[0]], c1 = ws.code[idx[1]], c2 = ws.code[idx[2]];
  if ((c0 | c1 | c2) & kNonFinite) {
    ++stats_.degenerate;
    return;
  }
  if (c0 & c1 & c2 & kOutside) {
    ++stats_.clipped;
    return;
  }
  const std::uint32_t planes = (c0 | c1 | c2) & kClipPlanes;
  Corners corners;
  if (planes != 0) {
    corner_colors(idx, true, two_side_, corners);
    clipped_triangle(idx, corners.front, corners.back, planes);
    return;
  }
  const WindowVertex& w0 = ws.window[idx[0]];
  const WindowVertex& w1 = ws.window[idx[1]];
  const WindowVertex& w2 = ws.window[idx[2]];
  // The facing of the triangle the rasterizer draws: its snapped area.
  const std::int64_t area = gl_area(w0.s, w1.s, w2.s);
  if (area == 0) {
    ++stats_.degenerate;
    return;
  }
  const bool is_front = (area > 0) == (object_.front_face == FrontFace::Ccw);
  if (cull(is_front)) {
    ++stats_.culled;
    return;
  }
  const bool use_back = two_side_ && !is_front;
  corner_colors(idx, !use_back, use_back, corners);
  const auto& colors = use_back ? corners.back : corners.front;
  std::array<ScreenVertex, 3> v{w0.s, w1.s, w2.s};
  const bool has_uv = data_->uvs.size() == data_->positions.size();
  for (int k = 0; k < 3; ++k) {
    v[k].color = *colors[k];
    if (has_uv) v[k].uv = data_->uvs[idx[k]];
  }
  emit(v[0], v[1], v[2]);
}

void MeshStage::corner_colors(const std::array<int, 3>& idx, bool want_front, bool want_back,
                              Corners& c) {
  Workspace& ws = workspace();
  const bool flat = object_.shading == Shading::Flat;
  if (face_lit_) {
    const Vec3& e0 = ws.eye[idx[0]];
    Vec3 n = normalized(cross(sub(ws.eye[idx[1]], e0), sub(ws.eye[idx[2]], e0)));
    if (object_.front_face == FrontFace::Cw) n = {-n[0], -n[1], -n[2]};
    for (int k = flat ? 2 : 0; k < 3; ++k) {  // flat: only the provoking vertex's colour is used
      if (want_front) {
        const auto f = detail::light_vertex(lighting_, ws.eye[idx[k]], n);
        c.face_front[k] = {f[0], f[1], f[2], 1};
      }
      if (want_back) {
        const auto b = detail::light_vertex(lighting_, ws.eye[idx[k]], {-n[0], -n[1], -n[2]});
        c.face_back[k] = {b[0], b[1], b[2], 1};
      }
    }
    for (int k = 0; k < 3; ++k) {
      c.front[k] = &c.face_front[flat ? 2 : k];
      c.back[k] = two_side_ ? &c.face_back[flat ? 2 : k] : c.front[k];
    }
    return;
  }
  for (int k = 0; k < 3; ++k) {
    const int j = idx[flat ? 2 : k];
    if (prim_->lit) {
      std::uint8_t& done = ws.done[j];
      const Vec3& ne = ws.normal[j];
      if (want_front && !(done & 1)) {
        const auto f = detail::light_vertex(lighting_, ws.eye[j], ne);
        ws.front[j] = {f[0], f[1], f[2], 1};
        done |= 1;
      }
      if (want_back && !(done & 2)) {
        const auto b = detail::light_vertex(lighting_, ws.eye[j], {-ne[0], -ne[1], -ne[2]});
        ws.back[j] = {b[0], b[1], b[2], 1};
        done |= 2;
      }
    }
    c.front[k] = &ws.front[j];
    c.back[k] = two_side_ ? &ws.back[j] : &ws.front[j];
  }
}

// Sutherland-Hodgman against the planes a vertex is outside of, in clip
// space (attributes linear in clip space, as GL's clipper), near first so
// that every later vertex has w > 0; then a fan (0, i, i + 1).
void MeshStage::clipped_triangle(const std::array<int, 3>& idx,
                                 const std::array<const Color*, 3>& front,
                                 const std::array<const Color*, 3>& back, std::uint32_t planes) {
  Workspace& ws = workspace();
  constexpr int kMax = 3 + 6;  // each plane adds at most one vertex
  ClipVertex buf[2][kMax];
  int count = 3;
  const bool has_uv = data_->uvs.size() == data_->positions.size();
  for (int k = 0; k < 3; ++k) {
    const auto& c = ws.clip[idx[k]];
    buf[0][k] = {c[0], c[1], c[2], c[3], *front[k], *back[k],
                 has_uv ? data_->uvs[idx[k]] : std::array<float, 2>{0, 0}};
  }
  int cur = 0;
  for (int plane = 0; plane < 6 && count >= 3; ++plane) {
    if (!(planes & (1u << plane))) continue;
    const ClipVertex* in = buf[cur];
    ClipVertex* out = buf[cur ^ 1];
    int n = 0;
    for (int i = 0; i < count; ++i) {
      const ClipVertex& a = in[i];
      const ClipVertex& b = in[(i + 1) % count];
      const double da = planes_.distance(plane, a), db = planes_.distance(plane, b);
      if (da >= 0) out[n++] = a;
      if ((da >= 0) != (db >= 0)) {
        // From the inside vertex towards the outside one, so that the two
        // triangles sharing an edge compute the same point.
        const ClipVertex& p = da >= 0 ? a : b;
        const ClipVertex& q = da >= 0 ? b : a;
        const double dp = da >= 0 ? da : db, dq = da >= 0 ? db : da;
        const double s = dp / (dp - dq);
        auto lerp = [s](double u, double v) { return u + s * (v - u); };
        ClipVertex& r = out[n++];
        r.x = lerp(p.x, q.x);
        r.y = lerp(p.y, q.y);
        r.z = lerp(p.z, q.z);
        r.w = lerp(p.w, q.w);
        for (int k = 0; k < 4; ++k) {
          r.front[k] = static_cast<float>(lerp(p.front[k], q.front[k]));
          r.back[k] = static_cast<float>(lerp(p.back[k], q.back[k]));
        }
        for (int k = 0; k < 2; ++k) r.uv[k] = static_cast<float>(lerp(p.uv[k], q.uv[k]));
      }
    }
    count = n;
    cur ^= 1;
  }
  if (count < 3) {
    ++stats_.clipped;
    return;
  }
  const ClipVertex* poly = buf[cur];
  WindowVertex win[kMax];
  for (int i = 0; i < count; ++i) {
    to_window(poly[i].x, poly[i].y, poly[i].z, poly[i].w, width_, height_, win[i]);
    win[i].s.uv = poly[i].uv;
  }
  // Each piece as the rasterizer draws it: faced, culled and coloured by
  // its own snapped area.
  const bool flat = object_.shading == Shading::Flat;
  int drawn = 0, culled = 0;
  for (int i = 1; i + 1 < count; ++i) {
    std::array<ScreenVertex, 3> v{win[0].s, win[i].s, win[i + 1].s};
    const std::int64_t area = gl_area(v[0], v[1], v[2]);
    if (area == 0) continue;
    const bool is_front = (area > 0) == (object_.front_face == FrontFace::Ccw);
    if (cull(is_front)) {
      ++culled;
      continue;
    }
    const bool use_back = two_side_ && !is_front;
    const int corner[3] = {0, i, i + 1};
    for (int k = 0; k < 3; ++k) {
      // Flat: the original triangle's last vertex's colour on every piece.
      const ClipVertex& c = poly[corner[k]];
      v[k].color = flat ? (use_back ? *back[2] : *front[2]) : (use_back ? c.back : c.front);
    }
    emit(v[0], v[1], v[2]);
    ++drawn;
  }
  if (drawn == 0) ++(culled > 0 ? stats_.culled : stats_.degenerate);
}

}  // namespace

Mat4 pass_projection(const Camera& camera, int width, int height, const PassView& view) {
  const double w = width, h = height;
  if (camera.type == Projection::Orthographic) {
    // The window shifted by (dx, dy) px: the sample point moves dx right
    // and dy down (image y down, GL's up). No lens for an orthographic eye.
    const double sx = view.dx * 2 * camera.xmag / w;
    const double sy = -view.dy * 2 * camera.ymag / h;
    return ortho(-camera.xmag + sx, camera.xmag + sx, -camera.ymag + sy, camera.ymag + sy,
                 camera.near, camera.far);
  }
  // gluPerspective's window at the near plane, then accFrustum's shift with
  // pixdx = -dx, pixdy = dy, eyedx = lu * aperture, eyedy = lv * aperture.
  const double top = camera.near * std::tan(camera.yfov * kPi / 360);
  const double right = top * w / h;
  const double ex = view.lu * camera.aperture, ey = view.lv * camera.aperture;
  const double sx = -(-view.dx * 2 * right / w + ex * camera.near / camera.focus);
  const double sy = -(view.dy * 2 * top / h + ey * camera.near / camera.focus);
  return frustum(-right + sx, right + sx, -top + sy, top + sy, camera.near, camera.far);
}

Mat4 pass_view(const Camera& camera, const PassView& view) {
  Mat4 eye = camera.view_at(view.time);
  if (camera.type == Projection::Orthographic || camera.aperture == 0) return eye;
  // T(-lu a, -lv a, 0) * view: accFrustum's glTranslatef(-eyedx, -eyedy, 0).
  Mat4 t;
  t.at(0, 3) = -view.lu * camera.aperture;
  t.at(1, 3) = -view.lv * camera.aperture;
  return t * eye;
}

void vertex_stage(const World& world, int width, int height, const PassView& view,
                  std::vector<ScreenTriangle>& out, PipelineStats& stats) {
  const Mat4 projection = pass_projection(world.camera, width, height, view);
  const Mat4 eye = pass_view(world.camera, view);
  const TextureIndex textures(world);
  std::size_t total = 0;
  for (const MeshObject& m : world.meshes) total += triangles_of(m);
  reserve_more(out, total);
  for (std::size_t m = 0; m < world.meshes.size(); ++m)
    MeshStage(world, static_cast<int>(m), width, height, view, projection, eye, textures, out, stats)
        .run();
}

void vertex_stage_mesh(const World& world, int mesh, int width, int height, const PassView& view,
                       std::vector<ScreenTriangle>& out, PipelineStats& stats) {
  const Mat4 projection = pass_projection(world.camera, width, height, view);
  const Mat4 eye = pass_view(world.camera, view);
  const TextureIndex textures(world);
  // std::out_of_range for a bad index, not a wild read.
  reserve_more(out, triangles_of(world.meshes.at(static_cast<std::size_t>(mesh))));
  MeshStage(world, mesh, width, height, view, projection, eye, textures, out, stats).run();
}

std::vector<const Texture*> texture_table(const World& world) { return TextureIndex(world).table; }

Box mesh_screen_bounds(const World& world, int mesh, int width, int height, const PassView& view) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const Box unbounded{-kInf, -kInf, kInf, kInf, true};
  const Box empty{0, 0, -1, -1};
  const Mat4 projection = pass_projection(world.camera, width, height, view);
  const Mat4 eye = pass_view(world.camera, view);
  const MeshObject& object = world.meshes[mesh];
  const Planes planes(width, height, view.reach);
  double x0 = kInf, y0 = kInf, x1 = -kInf, y1 = -kInf;
  for (std::size_t p = 0; p < object.primitives.size(); ++p) {
    const Primitive& prim = object.primitives[p];
    if (!prim.data || prim.data->positions.empty()) continue;
    std::array<double, 3> lo{kInf, kInf, kInf}, hi{-kInf, -kInf, -kInf};
    for (const auto& q : prim.data->positions)
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], static_cast<double>(q[k]));
        hi[k] = std::max(hi[k], static_cast<double>(q[k]));
      }
    const Mat4 pmv = projection * eye * object.model_at(static_cast<int>(p), view.time, world.fps);
    std::uint32_t all = ~0u;
    bool anywhere = false;  // a corner behind the near plane (or past the guard band)
    WindowVertex corner[8];
    for (int c = 0; c < 8; ++c) {
      const Vec4 v{(c & 1) ? hi[0] : lo[0], (c & 2) ? hi[1] : lo[1], (c & 4) ? hi[2] : lo[2], 1};
      const Vec4 q = pmv * v;
      const std::uint32_t code = planes.outcode(q[0], q[1], q[2], q[3]);
      if (code & kNonFinite) return unbounded;
      all &= code;
      if (code & (kNear | kGuardL | kGuardR | kGuardT | kGuardB)) anywhere = true;
      else to_window(q[0], q[1], q[2], q[3], width, height, corner[c]);
    }
    if (all & kOutside) continue;  // this primitive is wholly outside
    if (anywhere) return unbounded;
    for (const WindowVertex& c : corner) {
      x0 = std::min(x0, c.xw);
      x1 = std::max(x1, c.xw);
      y0 = std::min(y0, c.yw);
      y1 = std::max(y1, c.yw);
    }
  }
  if (x0 > x1) return empty;
  // Snapping moves a vertex by at most half a step: one step of margin.
  constexpr double margin = 1.0 / kSubpixelOne;
  return Box{x0 - margin, y0 - margin, x1 + margin, y1 + margin};
}

}  // namespace accumcl
