// 3D scenes: what a scene with a `camera` key describes (docs/render.md,
// "3D scenes"). A plain description, as scene.hpp's 2D objects are: the
// loader (host/src/world/) builds it from the scene file, glTF and OBJ files;
// the triangle pipeline (mesh_pipeline.hpp) draws it.
//
// Conventions, as OpenGL 1.x's:
// - world and eye space are right-handed; the camera looks down -z of eye
//   space with +y up; a camera at the origin looking down -z with up +y has
//   the identity view, so world coordinates are what a GL program that set
//   its lights under an identity modelview gave;
// - matrices are column-major (m[col * 4 + row]) and act on column vectors;
// - angles in scene files are degrees (rotation, yfov); angular velocities
//   are turns per frame; motion (velocity, acceleration) is in scene units
//   per frame, as the 2D motions;
// - texture coordinates: (0, 0) is the first texel of the image's first
//   (top) row, as glTF's, and as glTexImage2D given the file's rows in order;
//   the OBJ loader turns OBJ's v (0 at the bottom) into 1 - v;
// - colours are linear RGBA in [0, 1]; texels are their stored values / 255
//   (/ 65535 for 16-bit), not linearised, as a GL 1.x program uploaded them.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace accumcl {

using Vec3 = std::array<double, 3>;
using Vec4 = std::array<double, 4>;

// 4 x 4 matrix, column-major as OpenGL's, acting on column vectors.
struct Mat4 {
  std::array<double, 16> m{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

  double& at(int row, int col) { return m[col * 4 + row]; }
  double at(int row, int col) const { return m[col * 4 + row]; }
  static Mat4 identity() { return Mat4{}; }
  Mat4 operator*(const Mat4& b) const {
    Mat4 r;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        double s = 0;
        for (int k = 0; k < 4; ++k) s += at(i, k) * b.at(k, j);
        r.at(i, j) = s;
      }
    return r;
  }
  Vec4 operator*(const Vec4& v) const {
    Vec4 r{};
    for (int i = 0; i < 4; ++i)
      r[i] = at(i, 0) * v[0] + at(i, 1) * v[1] + at(i, 2) * v[2] + at(i, 3) * v[3];
    return r;
  }
};

// glTranslated, glScaled, glRotated (angle in degrees about axis, normalised).
Mat4 translate(const Vec3& t);
Mat4 scale(const Vec3& s);
Mat4 rotate(const Vec3& axis, double degrees);
// The rotation of unit quaternion q = (x, y, z, w) (glTF's order).
Mat4 rotate_quaternion(const Vec4& q);
// The general inverse (cofactors, double); the upper 3 x 3's inverse
// transpose is the normal matrix.
Mat4 inverse(const Mat4& a);

// Motion of an object or the camera, as the 2D motions: the translation
// moves by velocity t + acceleration t^2 / 2 (t in frames); an object also
// turns angular_velocity turns per frame about `axis` through its
// translation.
struct Motion3 {
  Vec3 velocity{0, 0, 0};
  Vec3 acceleration{0, 0, 0};
  double angular_velocity = 0;  // turns per frame
  Vec3 axis{0, 1, 0};

  Vec3 offset_at(double t) const {
    return {velocity[0] * t + 0.5 * acceleration[0] * t * t,
            velocity[1] * t + 0.5 * acceleration[1] * t * t,
            velocity[2] * t + 0.5 * acceleration[2] * t * t};
  }
  bool moves() const {
    return velocity != Vec3{0, 0, 0} || acceleration != Vec3{0, 0, 0} || angular_velocity != 0;
  }
};

enum class Projection { Perspective, Orthographic };

struct Camera {
  Projection type = Projection::Perspective;
  double yfov = 45;  // degrees, perspective: gluPerspective's fovy, aspect = width / height
  double xmag = 1;   // orthographic: half the view's width and height in scene units (glTF)
  double ymag = 1;
  double near = 1;
  double far = 100;  // +inf: a glTF perspective camera without zfar (the infinite projection)
  // The eye at rest: gluLookAt(position, target, up).
  Vec3 position{0, 0, 0};
  Vec3 target{0, 0, -1};
  Vec3 up{0, 1, 0};
  // A glTF camera: its node's world matrix (camera to world) at rest
  // replaces position/target/up.
  std::optional<Mat4> camera_to_world;
  // Depth of field (perspective only): the lens offset (lu, lv) of a pass
  // moves the eye by (lu, lv) * aperture in eye space and shears the window
  // so that the plane at distance `focus` stays in place (accFrustum).
  double aperture = 0;
  double focus = 1;
  // Translates the eye (and its target) over time.
  Motion3 motion;

  // World to eye at time t (frames), without lens offset.
  Mat4 view_at(double t) const;
};

// One light, with OpenGL's meaning (glLightfv): position in world
// coordinates, w = 0 directional (towards the light), w = 1 positional.
struct Light {
  Vec4 position{0, 0, 1, 0};
  Vec3 ambient{0, 0, 0};
  Vec3 diffuse{1, 1, 1};
  Vec3 specular{1, 1, 1};
  Vec3 spot_direction{0, 0, -1};
  double spot_exponent = 0;
  double spot_cutoff = 180;  // degrees; 180: not a spotlight
  double constant_attenuation = 1;
  double linear_attenuation = 0;
  double quadratic_attenuation = 0;
};
inline constexpr int kMaxLights = 8;  // GL_MAX_LIGHTS of the era
// A scene's bounds (docs/reliability.md, "3D scenes"): the device's memory is
// not known when the scene loads, so the triangles (summed over every mesh
// and every glTF node that draws one) are bounded by a constant: 2^24, about
// 2.7 GB at some 164 bytes a triangle (mesh data of about 36 bytes, a pass's
// 128-byte ScreenTriangle); a texture's texels by 2^26 (1 GiB of float RGBA).
inline constexpr std::int64_t kMaxWorldTriangles = std::int64_t{1} << 24;
inline constexpr std::int64_t kMaxTextureTexels = std::int64_t{1} << 26;

struct LightModel {
  Vec3 ambient{0.2, 0.2, 0.2};
  bool local_viewer = false;
  bool two_side = false;
};

// glMaterialfv's front-and-back material (RGB; alpha is the diffuse alpha, 1).
struct Material {
  Vec3 ambient{0.2, 0.2, 0.2};
  Vec3 diffuse{0.8, 0.8, 0.8};
  Vec3 specular{0, 0, 0};
  Vec3 emission{0, 0, 0};
  double shininess = 0;
};

enum class Wrap { Repeat, Clamp };

// A base colour texture: RGBA texels, row 0 the image's top row (texture
// coordinate t = 0), sampled bilinearly (GL_LINEAR) with perspective-correct
// coordinates and modulating the colour (GL_MODULATE).
struct Texture {
  std::string path;  // for messages
  int width = 0;
  int height = 0;
  std::vector<std::array<float, 4>> texels;  // width * height, row-major
  Wrap wrap_s = Wrap::Repeat;
  Wrap wrap_t = Wrap::Repeat;
};

// Object-space geometry of one primitive. normals, colors and uvs are empty
// or one per position.
struct MeshData {
  std::vector<std::array<float, 3>> positions;
  std::vector<std::array<float, 3>> normals;
  std::vector<std::array<float, 4>> colors;
  std::vector<std::array<float, 2>> uvs;
  std::vector<std::array<std::uint32_t, 3>> triangles;  // counter-clockwise front faces as given
};

enum class Interpolation { Step, Linear, CubicSpline };

// One glTF animation channel of a node: keyframe times in seconds
// (ascending) and values, `width` numbers per key (3 for translation and
// scale, 4 for a rotation quaternion x, y, z, w); CUBICSPLINE keys hold
// in-tangent, value, out-tangent (3 * width numbers per key), as glTF's.
struct AnimationChannel {
  enum class Path { Translation, Rotation, Scale };
  Path path = Path::Translation;
  Interpolation interpolation = Interpolation::Linear;
  std::vector<double> times;
  std::vector<double> values;

  int width() const { return path == Path::Rotation ? 4 : 3; }
  // The channel's value at `seconds` (clamped to the keys' range; rotations
  // normalised: LINEAR by spherical interpolation, as glTF's).
  std::vector<double> evaluate(double seconds) const;
};

// A glTF node: TRS (or a fixed matrix), its parent (-1: a root) and the
// channels that animate it.
struct GltfNode {
  int parent = -1;
  Vec3 translation{0, 0, 0};
  Vec4 rotation{0, 0, 0, 1};  // quaternion x, y, z, w
  Vec3 scale{1, 1, 1};
  std::optional<Mat4> matrix;
  std::vector<AnimationChannel> channels;

  // T * R * S at `seconds`, channels applied (or the fixed matrix).
  Mat4 local_at(double seconds) const;
};

enum class Shading { Smooth, Flat };
enum class FrontFace { Ccw, Cw };
enum class FaceCull { None, Back, Front, FrontAndBack };

// One drawable: geometry and how it is coloured.
struct Primitive {
  std::shared_ptr<const MeshData> data;
  // Lit by the fixed-function equation (material, lights) or unlit (color,
  // times the vertex colours and the texture where present).
  bool lit = false;
  Material material;
  std::array<float, 4> color{1, 1, 1, 1};  // unlit colour / glTF base colour factor
  std::shared_ptr<const Texture> texture;  // null: none
  int node = -1;                           // glTF: the node whose world matrix places it
};

// A `"type": "mesh"` object of a scene.
struct MeshObject {
  std::string name;  // for messages: "teapot.obj", "objects[2]"
  std::vector<Primitive> primitives;
  // glTF: the file's node hierarchy (a primitive's node, then its parents).
  std::shared_ptr<const std::vector<GltfNode>> nodes;
  // model = T(translation + motion offset) * R(axis, turn at t) * R(rotation) * S(scale) [* node world]
  Vec3 translation{0, 0, 0};
  Vec3 rotation_axis{0, 1, 0};
  double rotation_degrees = 0;
  Vec3 scale{1, 1, 1};
  Motion3 motion;
  FrontFace front_face = FrontFace::Ccw;
  FaceCull cull = FaceCull::None;
  Shading shading = Shading::Smooth;

  // Object to world of primitive `p` at time t (frames; fps turns frames
  // into the glTF animation's seconds).
  Mat4 model_at(int p, double t, double fps) const;
  // True when some pose changes with time (motion or animation channels).
  bool moves() const;
};

struct World {
  Camera camera;
  LightModel light_model;
  std::vector<Light> lights;  // at most kMaxLights
  std::vector<MeshObject> meshes;
  double fps = 24;  // frames per second: frame time to glTF animation seconds
  // Every file the loader read for it (mesh files, .mtl files, textures, a
  // glTF's external buffers and images), as opened, each once: what a cache
  // keyed by the scene's text must also hash (the study's references do so
  // for sprites).
  std::vector<std::string> files;
  // What the loader read and left out, for the command to print as notes
  // ("m.glb: morph targets ... ignored").
  std::vector<std::string> notes;

  bool moves() const;  // the camera or some mesh moves
  std::int64_t triangles() const;
};

}  // namespace accumcl
