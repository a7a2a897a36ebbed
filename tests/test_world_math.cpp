// The maths of accumcl/world.hpp against closed forms: OpenGL's rotation,
// the inverse, gluLookAt, quaternions, glTF animation channels (STEP,
// LINEAR with slerp, CUBICSPLINE) and an object's pose over time.
#include "accumcl/world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

namespace accumcl {
namespace {

constexpr double kPi = std::numbers::pi;

void expect_near(const Vec4& a, const Vec4& b, double tol = 1e-12) {
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(a[i], b[i], tol) << "component " << i;
}

void expect_matrix_near(const Mat4& a, const Mat4& b, double tol = 1e-12) {
  for (int i = 0; i < 16; ++i) EXPECT_NEAR(a.m[i], b.m[i], tol) << "element " << i;
}

TEST(WorldMath, RotateTurnsCounterClockwiseAboutTheAxis) {
  // 90 degrees about +z takes +x to +y (right-handed, as glRotated).
  expect_near(rotate({0, 0, 1}, 90) * Vec4{1, 0, 0, 1}, {0, 1, 0, 1});
  // about +y takes +z to +x; about +x takes +y to +z.
  expect_near(rotate({0, 1, 0}, 90) * Vec4{0, 0, 1, 1}, {1, 0, 0, 1});
  expect_near(rotate({0, 2, 0}, 90) * Vec4{0, 0, 1, 1}, {1, 0, 0, 1});
  expect_near(rotate({1, 0, 0}, 90) * Vec4{0, 1, 0, 1}, {0, 0, 1, 1});
  // 120 degrees about (1,1,1) cycles the axes x -> y -> z.
  expect_near(rotate({1, 1, 1}, 120) * Vec4{1, 0, 0, 0}, {0, 1, 0, 0});
}

TEST(WorldMath, QuaternionEqualsAxisAngle) {
  const double a = 37.0, h = a * kPi / 360.0;
  const Vec3 axis{0.2, -0.5, 0.8};
  const double n = std::sqrt(0.04 + 0.25 + 0.64);
  const Vec4 q{std::sin(h) * axis[0] / n, std::sin(h) * axis[1] / n, std::sin(h) * axis[2] / n,
               std::cos(h)};
  expect_matrix_near(rotate_quaternion(q), rotate(axis, a));
}

TEST(WorldMath, InverseTimesMatrixIsIdentity) {
  const Mat4 m = translate({1, -2, 3}) * rotate({1, 2, 3}, 40) * scale({2, 0.5, 3});
  expect_matrix_near(inverse(m) * m, Mat4::identity());
  expect_matrix_near(m * inverse(m), Mat4::identity());
  Mat4 p;  // a projective matrix too
  p.at(3, 2) = -1;
  p.at(3, 3) = 0;
  p.at(2, 3) = -2;
  expect_matrix_near(inverse(p) * p, Mat4::identity());
}

TEST(WorldMath, DefaultCameraHasTheIdentityView) {
  Camera c;  // at the origin, looking down -z, up +y
  expect_matrix_near(c.view_at(0), Mat4::identity());
  // Looking from +x at the origin: the origin lies at eye z = -distance.
  c.position = {5, 0, 0};
  c.target = {0, 0, 0};
  expect_near(c.view_at(0) * Vec4{0, 0, 0, 1}, {0, 0, -5, 1});
  // Facing -x with +y up, the eye's right is forward x up = -z: world +z
  // is to its left.
  expect_near(c.view_at(0) * Vec4{0, 0, 1, 0}, {-1, 0, 0, 0});
  // The camera's motion moves the eye and its target: at t = 2 with
  // velocity (0, 1, 0) and acceleration (0, 0.5, 0) the eye is at y = 3.
  c.motion.velocity = {0, 1, 0};
  c.motion.acceleration = {0, 0.5, 0};
  expect_near(c.view_at(2) * Vec4{0, 3, 0, 1}, {0, 0, -5, 1});
}

TEST(WorldMath, GltfCameraMatrixIsInverted) {
  Camera c;
  c.camera_to_world = translate({0, 0, 10});
  expect_near(c.view_at(0) * Vec4{0, 0, 0, 1}, {0, 0, -10, 1});
}

AnimationChannel channel(AnimationChannel::Path path, Interpolation interp,
                         std::vector<double> times, std::vector<double> values) {
  AnimationChannel c;
  c.path = path;
  c.interpolation = interp;
  c.times = std::move(times);
  c.values = std::move(values);
  return c;
}

TEST(WorldMath, StepAndLinearChannels) {
  using P = AnimationChannel::Path;
  const auto step = channel(P::Translation, Interpolation::Step, {1, 2}, {0, 0, 0, 4, 6, 8});
  EXPECT_EQ(step.evaluate(0.5), (std::vector<double>{0, 0, 0}));   // before the first key
  EXPECT_EQ(step.evaluate(1.99), (std::vector<double>{0, 0, 0}));
  EXPECT_EQ(step.evaluate(2.0), (std::vector<double>{4, 6, 8}));
  EXPECT_EQ(step.evaluate(9.0), (std::vector<double>{4, 6, 8}));    // after the last
  const auto lin = channel(P::Scale, Interpolation::Linear, {1, 2}, {1, 1, 1, 3, 5, 9});
  const std::vector<double> v = lin.evaluate(1.25);
  EXPECT_NEAR(v[0], 1.5, 1e-15);
  EXPECT_NEAR(v[1], 2.0, 1e-15);
  EXPECT_NEAR(v[2], 3.0, 1e-15);
}

TEST(WorldMath, LinearRotationIsSlerpOnTheShorterArc) {
  using P = AnimationChannel::Path;
  // From the identity to 160 degrees about z; a quarter of the way is 40 degrees.
  const double h = 80.0 * kPi / 180.0;
  const auto rot = channel(P::Rotation, Interpolation::Linear, {0, 1},
                           {0, 0, 0, 1, 0, 0, std::sin(h), std::cos(h)});
  const std::vector<double> q = rot.evaluate(0.25);
  const double g = 20.0 * kPi / 180.0;
  EXPECT_NEAR(q[2], std::sin(g), 1e-12);
  EXPECT_NEAR(q[3], std::cos(g), 1e-12);
  // The same end given as -q (the same rotation): still the short way.
  const auto neg = channel(P::Rotation, Interpolation::Linear, {0, 1},
                           {0, 0, 0, 1, 0, 0, -std::sin(h), -std::cos(h)});
  const std::vector<double> r = neg.evaluate(0.25);
  EXPECT_NEAR(std::abs(r[2]), std::sin(g), 1e-12);
  EXPECT_NEAR(std::abs(r[3]), std::cos(g), 1e-12);
}

TEST(WorldMath, CubicSplineIsHermiteWithTangentsScaledByTheInterval) {
  using P = AnimationChannel::Path;
  // One component of interest (x): keys at t = 0 and 2, values 0 and 4,
  // out-tangent of key 0 = 1, in-tangent of key 1 = 3 (per second).
  // p(s) = h00*0 + h10*2*1 + h01*4 + h11*2*3 at s = (t - 0)/2.
  const auto c = channel(P::Translation, Interpolation::CubicSpline, {0, 2},
                         {/*key 0*/ 0, 0, 0, 0, 0, 0, 1, 0, 0,
                          /*key 1*/ 3, 0, 0, 4, 0, 0, 0, 0, 0});
  for (double t : {0.3, 1.0, 1.7}) {
    const double s = t / 2, s2 = s * s, s3 = s2 * s;
    const double expect = (s3 - 2 * s2 + s) * 2 * 1 + (-2 * s3 + 3 * s2) * 4 + (s3 - s2) * 2 * 3;
    EXPECT_NEAR(c.evaluate(t)[0], expect, 1e-12) << "t = " << t;
  }
  EXPECT_EQ(c.evaluate(5)[0], 4);
}

TEST(WorldMath, ModelIsTranslationTurnRotationScaleThenNodes) {
  MeshObject m;
  m.primitives.resize(1);
  m.translation = {1, 0, 0};
  m.scale = {2, 2, 2};
  m.rotation_axis = {0, 0, 1};
  m.rotation_degrees = 90;
  m.motion.velocity = {0, 0, -1};
  m.motion.angular_velocity = 0.25;  // a quarter turn per frame
  m.motion.axis = {0, 0, 1};
  // (1, 0, 0): scaled to (2, 0, 0), rotated 90 to (0, 2, 0), turned a
  // quarter more at t = 1 to (-2, 0, 0), then moved to (1 - 2, 0, -1).
  expect_near(m.model_at(0, 1, 24) * Vec4{1, 0, 0, 1}, {-1, 0, -1, 1});
  EXPECT_TRUE(m.moves());

  // A node chain: parent translates by (0, 10, 0) animated linearly to
  // (0, 20, 0) over one second; the child scales by 3.
  auto nodes = std::make_shared<std::vector<GltfNode>>(2);
  (*nodes)[0].channels.push_back(channel(AnimationChannel::Path::Translation,
                                         Interpolation::Linear, {0, 1}, {0, 10, 0, 0, 20, 0}));
  (*nodes)[1].parent = 0;
  (*nodes)[1].scale = {3, 3, 3};
  MeshObject g;
  g.primitives.resize(1);
  g.primitives[0].node = 1;
  g.nodes = nodes;
  // frame 12 at 24 fps is 0.5 s: the parent is at y = 15.
  expect_near(g.model_at(0, 12, 24) * Vec4{1, 0, 0, 1}, {3, 15, 0, 1});
  EXPECT_TRUE(g.moves());
}

}  // namespace
}  // namespace accumcl
