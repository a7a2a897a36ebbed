// The maths of accumcl/world.hpp: OpenGL's matrix calls, gluLookAt, glTF's
// node transforms and animation channels, an object's pose at a time.
#include "accumcl/world.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace accumcl {
namespace {

Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 add(const Vec3& a, const Vec3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
Vec3 normalized(const Vec3& a) {
  const double n = std::sqrt(dot(a, a));
  return {a[0] / n, a[1] / n, a[2] / n};
}

// gluLookAt(eye, center, up): world to eye.
Mat4 look_at(const Vec3& eye, const Vec3& center, const Vec3& up) {
  const Vec3 f = normalized(sub(center, eye));
  const Vec3 s = normalized(cross(f, up));
  const Vec3 u = cross(s, f);
  Mat4 r;
  for (int c = 0; c < 3; ++c) {
    r.at(0, c) = s[c];
    r.at(1, c) = u[c];
    r.at(2, c) = -f[c];
  }
  return r * translate({-eye[0], -eye[1], -eye[2]});
}

double dot4(const double* a, const double* b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
}

// Spherical interpolation between unit quaternions a and b along the
// shorter arc (b negated where a . b < 0), normalised; the straight line
// where they are nearly equal.
void slerp(const double* a, const double* b, double s, double* out) {
  double d = dot4(a, b);
  double sign = 1;
  if (d < 0) {
    d = -d;
    sign = -1;
  }
  double wa = 1 - s, wb = s;
  if (d < 1 - 1e-9) {
    const double theta = std::acos(std::min(d, 1.0));
    const double st = std::sin(theta);
    wa = std::sin((1 - s) * theta) / st;
    wb = std::sin(s * theta) / st;
  }
  for (int i = 0; i < 4; ++i) out[i] = wa * a[i] + sign * wb * b[i];
  const double n = std::sqrt(dot4(out, out));
  for (int i = 0; i < 4; ++i) out[i] /= n;
}

}  // namespace

Mat4 translate(const Vec3& t) {
  Mat4 r;
  r.at(0, 3) = t[0];
  r.at(1, 3) = t[1];
  r.at(2, 3) = t[2];
  return r;
}

Mat4 scale(const Vec3& s) {
  Mat4 r;
  r.at(0, 0) = s[0];
  r.at(1, 1) = s[1];
  r.at(2, 2) = s[2];
  return r;
}

Mat4 rotate(const Vec3& axis, double degrees) {
  const double n = std::sqrt(dot(axis, axis));
  if (!(n > 0) || degrees == 0) return Mat4{};
  const double x = axis[0] / n, y = axis[1] / n, z = axis[2] / n;
  const double a = degrees * std::numbers::pi / 180.0;
  const double c = std::cos(a), s = std::sin(a), k = 1 - c;
  Mat4 r;
  r.at(0, 0) = x * x * k + c;
  r.at(0, 1) = x * y * k - z * s;
  r.at(0, 2) = x * z * k + y * s;
  r.at(1, 0) = y * x * k + z * s;
  r.at(1, 1) = y * y * k + c;
  r.at(1, 2) = y * z * k - x * s;
  r.at(2, 0) = x * z * k - y * s;
  r.at(2, 1) = y * z * k + x * s;
  r.at(2, 2) = z * z * k + c;
  return r;
}

Mat4 rotate_quaternion(const Vec4& q) {
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  Mat4 r;
  r.at(0, 0) = 1 - 2 * (y * y + z * z);
  r.at(0, 1) = 2 * (x * y - z * w);
  r.at(0, 2) = 2 * (x * z + y * w);
  r.at(1, 0) = 2 * (x * y + z * w);
  r.at(1, 1) = 1 - 2 * (x * x + z * z);
  r.at(1, 2) = 2 * (y * z - x * w);
  r.at(2, 0) = 2 * (x * z - y * w);
  r.at(2, 1) = 2 * (y * z + x * w);
  r.at(2, 2) = 1 - 2 * (x * x + y * y);
  return r;
}

Mat4 inverse(const Mat4& a) {
  // Cofactor expansion by 2 x 2 minors of the upper and lower row pairs.
  const auto& m = a.m;
  const double s0 = m[0] * m[5] - m[4] * m[1], s1 = m[0] * m[9] - m[8] * m[1];
  const double s2 = m[0] * m[13] - m[12] * m[1], s3 = m[4] * m[9] - m[8] * m[5];
  const double s4 = m[4] * m[13] - m[12] * m[5], s5 = m[8] * m[13] - m[12] * m[9];
  const double c5 = m[10] * m[15] - m[14] * m[11], c4 = m[6] * m[15] - m[14] * m[7];
  const double c3 = m[6] * m[11] - m[10] * m[7], c2 = m[2] * m[15] - m[14] * m[3];
  const double c1 = m[2] * m[11] - m[10] * m[3], c0 = m[2] * m[7] - m[6] * m[3];
  const double det = s0 * c5 - s1 * c4 + s2 * c3 + s3 * c2 - s4 * c1 + s5 * c0;
  const double d = 1.0 / det;
  Mat4 r;
  auto& o = r.m;
  o[0] = (m[5] * c5 - m[9] * c4 + m[13] * c3) * d;
  o[4] = (-m[4] * c5 + m[8] * c4 - m[12] * c3) * d;
  o[8] = (m[7] * s5 - m[11] * s4 + m[15] * s3) * d;
  o[12] = (-m[6] * s5 + m[10] * s4 - m[14] * s3) * d;
  o[1] = (-m[1] * c5 + m[9] * c2 - m[13] * c1) * d;
  o[5] = (m[0] * c5 - m[8] * c2 + m[12] * c1) * d;
  o[9] = (-m[3] * s5 + m[11] * s2 - m[15] * s1) * d;
  o[13] = (m[2] * s5 - m[10] * s2 + m[14] * s1) * d;
  o[2] = (m[1] * c4 - m[5] * c2 + m[13] * c0) * d;
  o[6] = (-m[0] * c4 + m[4] * c2 - m[12] * c0) * d;
  o[10] = (m[3] * s4 - m[7] * s2 + m[15] * s0) * d;
  o[14] = (-m[2] * s4 + m[6] * s2 - m[14] * s0) * d;
  o[3] = (-m[1] * c3 + m[5] * c1 - m[9] * c0) * d;
  o[7] = (m[0] * c3 - m[4] * c1 + m[8] * c0) * d;
  o[11] = (-m[3] * s3 + m[7] * s1 - m[11] * s0) * d;
  o[15] = (m[2] * s3 - m[6] * s1 + m[10] * s0) * d;
  return r;
}

Mat4 Camera::view_at(double t) const {
  const Vec3 off = motion.offset_at(t);
  if (camera_to_world) return inverse(translate(off) * *camera_to_world);
  return look_at(add(position, off), add(target, off), up);
}

std::vector<double> AnimationChannel::evaluate(double seconds) const {
  const int w = width();
  const bool cubic = interpolation == Interpolation::CubicSpline;
  const int stride = cubic ? 3 * w : w;
  const int value_at = cubic ? w : 0;  // the value within a key's numbers
  const std::size_t n = times.size();
  if (n == 0 || values.size() < n * static_cast<std::size_t>(stride))
    throw std::logic_error("AnimationChannel: keys and values disagree");
  auto key = [&](std::size_t k) { return values.data() + k * stride + value_at; };
  std::vector<double> out(key(0), key(0) + w);
  if (n == 1 || seconds <= times.front()) return out;
  if (seconds >= times.back()) {
    out.assign(key(n - 1), key(n - 1) + w);
    return out;
  }
  // The interval [times[k], times[k + 1]) holding `seconds`.
  const std::size_t k =
      static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), seconds) - times.begin()) - 1;
  const double td = times[k + 1] - times[k];
  const double s = td > 0 ? (seconds - times[k]) / td : 0.0;
  const double* a = key(k);
  const double* b = key(k + 1);
  switch (interpolation) {
    case Interpolation::Step:
      out.assign(a, a + w);
      break;
    case Interpolation::Linear:
      if (path == Path::Rotation) {
        slerp(a, b, s, out.data());
      } else {
        for (int i = 0; i < w; ++i) out[i] = a[i] + s * (b[i] - a[i]);
      }
      break;
    case Interpolation::CubicSpline: {
      // Hermite: value, out-tangent of key k, in-tangent and value of k + 1,
      // tangents scaled by the interval (glTF 2.0, Appendix C).
      const double* out_tangent = a + w;     // b_k
      const double* in_tangent = b - w;      // a_{k+1}
      const double s2 = s * s, s3 = s2 * s;
      const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s;
      const double h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
      for (int i = 0; i < w; ++i)
        out[i] = h00 * a[i] + h10 * td * out_tangent[i] + h01 * b[i] + h11 * td * in_tangent[i];
      if (path == Path::Rotation) {
        const double q = std::sqrt(dot4(out.data(), out.data()));
        for (int i = 0; i < 4; ++i) out[i] /= q;
      }
      break;
    }
  }
  return out;
}

Mat4 GltfNode::local_at(double seconds) const {
  if (matrix && channels.empty()) return *matrix;
  Vec3 t = translation, s = scale;
  Vec4 r = rotation;
  for (const AnimationChannel& c : channels) {
    const std::vector<double> v = c.evaluate(seconds);
    switch (c.path) {
      case AnimationChannel::Path::Translation: t = {v[0], v[1], v[2]}; break;
      case AnimationChannel::Path::Rotation: r = {v[0], v[1], v[2], v[3]}; break;
      case AnimationChannel::Path::Scale: s = {v[0], v[1], v[2]}; break;
    }
  }
  return translate(t) * rotate_quaternion(r) * accumcl::scale(s);
}

Mat4 MeshObject::model_at(int p, double t, double fps) const {
  const Vec3 off = motion.offset_at(t);
  Mat4 m = translate(add(translation, off)) *
           rotate(motion.axis, 360.0 * motion.angular_velocity * t) *
           rotate(rotation_axis, rotation_degrees) * accumcl::scale(scale);
  const int node = primitives.at(static_cast<std::size_t>(p)).node;
  if (node < 0 || !nodes) return m;
  const double seconds = t / fps;
  // The node's world matrix: its ancestors' local matrices, root first.
  Mat4 world = Mat4::identity();
  for (int n = node; n >= 0; n = (*nodes)[static_cast<std::size_t>(n)].parent)
    world = (*nodes)[static_cast<std::size_t>(n)].local_at(seconds) * world;
  return m * world;
}

bool MeshObject::moves() const {
  if (motion.moves()) return true;
  if (!nodes) return false;
  for (const Primitive& prim : primitives)
    for (int n = prim.node; n >= 0; n = (*nodes)[static_cast<std::size_t>(n)].parent)
      if (!(*nodes)[static_cast<std::size_t>(n)].channels.empty()) return true;
  return false;
}

bool World::moves() const {
  if (camera.motion.moves()) return true;
  return std::any_of(meshes.begin(), meshes.end(), [](const MeshObject& m) { return m.moves(); });
}

std::int64_t World::triangles() const {
  std::int64_t n = 0;
  for (const MeshObject& m : meshes)
    for (const Primitive& p : m.primitives)
      if (p.data) n += static_cast<std::int64_t>(p.data->triangles.size());
  return n;
}

}  // namespace accumcl
