// Mesa's llvmpipe drawing an accumcl::World as an accumulation-buffer
// program did (tests/mesa_world.hpp). Everything geometric goes through GL:
// glFrustum / glOrtho with accFrustum's jitter, the view as gluLookAt builds
// it, glTranslated / glRotated / glScaled for each mesh, glLightfv under the
// view, glNormal / glColor / glTexCoord per vertex in GL_TRIANGLES.
#include "mesa_world.hpp"

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <tuple>
#include <stdexcept>
#include <string>

#if ACCUMCL_HAVE_OSMESA
#include <GL/gl.h>
#include <GL/osmesa.h>
#endif

namespace accumcl::testing {

Image MesaFrame::to_image(int channels) const {
  Image im(width, height, channels);
  for (int y = 0; y < height; ++y)
    for (int x = 0; x < width; ++x)
      for (int c = 0; c < channels; ++c) im.at(x, y, c) = static_cast<float>(at(x, y, c)) / 255.0f;
  return im;
}

#if ACCUMCL_HAVE_OSMESA

namespace {

constexpr double kPi = 3.14159265358979323846;

void pin_llvmpipe() {
  // softpipe breaks ties on edges another way (docs: NOTES); the oracle is
  // llvmpipe.
  ::setenv("GALLIUM_DRIVER", "llvmpipe", 1);
}

// An OSMesa context over an RGBA8 frame: 24 depth bits, no stencil, 16
// accumulation bits.
class Context {
 public:
  Context(int w, int h) : w_(w), h_(h), frame_(static_cast<std::size_t>(w) * h * 4, 0) {
    pin_llvmpipe();
    ctx_ = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 16, nullptr);
    if (!ctx_) throw std::runtime_error("OSMesaCreateContextExt failed");
    if (!OSMesaMakeCurrent(ctx_, frame_.data(), GL_UNSIGNED_BYTE, w_, h_)) {
      OSMesaDestroyContext(ctx_);
      ctx_ = nullptr;
      throw std::runtime_error("OSMesaMakeCurrent failed");
    }
  }
  ~Context() {
    if (ctx_) OSMesaDestroyContext(ctx_);
  }
  Context(const Context&) = delete;
  Context& operator=(const Context&) = delete;

  MesaFrame read() const {
    glFinish();
    std::vector<std::uint8_t> rgba(static_cast<std::size_t>(w_) * h_ * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, w_, h_, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
    MesaFrame f;
    f.width = w_;
    f.height = h_;
    f.rgb.resize(static_cast<std::size_t>(w_) * h_ * 3);
    for (int y = 0; y < h_; ++y) {
      const int gl_row = h_ - 1 - y;  // GL's row 0 is the bottom one
      for (int x = 0; x < w_; ++x)
        for (int c = 0; c < 3; ++c)
          f.rgb[(static_cast<std::size_t>(y) * w_ + x) * 3 + c] =
              rgba[(static_cast<std::size_t>(gl_row) * w_ + x) * 4 + c];
    }
    return f;
  }

 private:
  int w_, h_;
  OSMesaContext ctx_ = nullptr;
  std::vector<std::uint8_t> frame_;
};

void check_gl(const char* where) {
  const GLenum e = glGetError();
  if (e != GL_NO_ERROR) throw std::runtime_error(std::string("GL error ") + std::to_string(e) + " at " + where);
}

// General 4 x 4 inverse by Gauss-Jordan elimination with partial pivoting
// (column-major, as GL's), for a glTF camera's camera-to-world matrix.
std::array<double, 16> invert(const std::array<double, 16>& m) {
  double a[4][8];
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      a[r][c] = m[c * 4 + r];
      a[r][c + 4] = r == c ? 1.0 : 0.0;
    }
  for (int c = 0; c < 4; ++c) {
    int p = c;
    for (int r = c + 1; r < 4; ++r)
      if (std::fabs(a[r][c]) > std::fabs(a[p][c])) p = r;
    if (a[p][c] == 0) throw std::runtime_error("singular camera matrix");
    for (int k = 0; k < 8; ++k) std::swap(a[c][k], a[p][k]);
    const double d = a[c][c];
    for (int k = 0; k < 8; ++k) a[c][k] /= d;
    for (int r = 0; r < 4; ++r)
      if (r != c) {
        const double f = a[r][c];
        for (int k = 0; k < 8; ++k) a[r][k] -= f * a[c][k];
      }
  }
  std::array<double, 16> out{};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out[c * 4 + r] = a[r][c + 4];
  return out;
}

// The rotation of unit quaternion (x, y, z, w), column-major.
std::array<double, 16> quaternion_matrix(double x, double y, double z, double w) {
  const double n = std::sqrt(x * x + y * y + z * z + w * w);
  x /= n;
  y /= n;
  z /= n;
  w /= n;
  return {1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w), 0,
          2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w), 0,
          2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y), 0,
          0, 0, 0, 1};
}

// The projection of one pass, as accPerspective / accFrustum build it:
// pixdx = -dx, pixdy = +dy (the sample point moves dx right, dy down in the
// image: the window moves the other way), eyedx = lu * aperture, eyedy = lv *
// aperture, the window sheared by eyed * near / focus; then the eye moved by
// glTranslated(-eyedx, -eyedy, 0) at the bottom of the modelview.
void load_projection(const Camera& cam, int width, int height, const MesaPass& pass) {
  const double pixdx = -pass.dx, pixdy = pass.dy;
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  if (cam.type == Projection::Perspective) {
    const double eyedx = pass.lu * cam.aperture, eyedy = pass.lv * cam.aperture;
    const double fov2 = cam.yfov * kPi / 180.0 / 2.0;
    const double top = cam.near / (std::cos(fov2) / std::sin(fov2));
    const double bottom = -top;
    const double right = top * (static_cast<double>(width) / height);
    const double left = -right;
    const double xwsize = right - left, ywsize = top - bottom;
    const double dx = -(pixdx * xwsize / width + eyedx * cam.near / cam.focus);
    const double dy = -(pixdy * ywsize / height + eyedy * cam.near / cam.focus);
    glFrustum(left + dx, right + dx, bottom + dy, top + dy, cam.near, cam.far);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glTranslated(-eyedx, -eyedy, 0.0);
  } else {
    const double left = -cam.xmag, right = cam.xmag, bottom = -cam.ymag, top = cam.ymag;
    const double dx = -(pixdx * (right - left) / width);
    const double dy = -(pixdy * (top - bottom) / height);
    glOrtho(left + dx, right + dx, bottom + dy, top + dy, cam.near, cam.far);
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
  }
}

// Multiplies the modelview by the camera's view at time t: gluLookAt's
// matrix (forward f, side s = f x up, u = s x f), eye and target moved by
// the camera's motion; or the inverse of a glTF camera's node matrix.
void multiply_view(const Camera& cam, double t) {
  const Vec3 off = cam.motion.offset_at(t);
  if (cam.camera_to_world) {
    const std::array<double, 16> inv = invert(cam.camera_to_world->m);
    glMultMatrixd(inv.data());
    glTranslated(-off[0], -off[1], -off[2]);
    return;
  }
  const double ex = cam.position[0] + off[0], ey = cam.position[1] + off[1], ez = cam.position[2] + off[2];
  double f[3] = {cam.target[0] + off[0] - ex, cam.target[1] + off[1] - ey, cam.target[2] + off[2] - ez};
  const double fl = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
  for (double& v : f) v /= fl;
  const double* up = cam.up.data();
  double s[3] = {f[1] * up[2] - f[2] * up[1], f[2] * up[0] - f[0] * up[2], f[0] * up[1] - f[1] * up[0]};
  const double sl = std::sqrt(s[0] * s[0] + s[1] * s[1] + s[2] * s[2]);
  for (double& v : s) v /= sl;
  const double u[3] = {s[1] * f[2] - s[2] * f[1], s[2] * f[0] - s[0] * f[2], s[0] * f[1] - s[1] * f[0]};
  // Rows s, u, -f (column-major storage).
  const double m[16] = {s[0], u[0], -f[0], 0, s[1], u[1], -f[1], 0, s[2], u[2], -f[2], 0, 0, 0, 0, 1};
  glMultMatrixd(m);
  glTranslated(-ex, -ey, -ez);
}

void set_lights(const World& world) {
  for (int i = 0; i < kMaxLights; ++i) glDisable(GL_LIGHT0 + i);
  for (std::size_t i = 0; i < world.lights.size() && i < static_cast<std::size_t>(kMaxLights); ++i) {
    const Light& l = world.lights[i];
    const GLenum id = GL_LIGHT0 + static_cast<GLenum>(i);
    const GLfloat pos[4] = {static_cast<GLfloat>(l.position[0]), static_cast<GLfloat>(l.position[1]),
                            static_cast<GLfloat>(l.position[2]), static_cast<GLfloat>(l.position[3])};
    const GLfloat amb[4] = {static_cast<GLfloat>(l.ambient[0]), static_cast<GLfloat>(l.ambient[1]),
                            static_cast<GLfloat>(l.ambient[2]), 1};
    const GLfloat dif[4] = {static_cast<GLfloat>(l.diffuse[0]), static_cast<GLfloat>(l.diffuse[1]),
                            static_cast<GLfloat>(l.diffuse[2]), 1};
    const GLfloat spe[4] = {static_cast<GLfloat>(l.specular[0]), static_cast<GLfloat>(l.specular[1]),
                            static_cast<GLfloat>(l.specular[2]), 1};
    const GLfloat dir[3] = {static_cast<GLfloat>(l.spot_direction[0]), static_cast<GLfloat>(l.spot_direction[1]),
                            static_cast<GLfloat>(l.spot_direction[2])};
    glLightfv(id, GL_POSITION, pos);  // under the view: world coordinates
    glLightfv(id, GL_AMBIENT, amb);
    glLightfv(id, GL_DIFFUSE, dif);
    glLightfv(id, GL_SPECULAR, spe);
    glLightfv(id, GL_SPOT_DIRECTION, dir);
    glLightf(id, GL_SPOT_EXPONENT, static_cast<GLfloat>(l.spot_exponent));
    glLightf(id, GL_SPOT_CUTOFF, static_cast<GLfloat>(l.spot_cutoff));
    glLightf(id, GL_CONSTANT_ATTENUATION, static_cast<GLfloat>(l.constant_attenuation));
    glLightf(id, GL_LINEAR_ATTENUATION, static_cast<GLfloat>(l.linear_attenuation));
    glLightf(id, GL_QUADRATIC_ATTENUATION, static_cast<GLfloat>(l.quadratic_attenuation));
    glEnable(id);
  }
  const GLfloat ga[4] = {static_cast<GLfloat>(world.light_model.ambient[0]),
                         static_cast<GLfloat>(world.light_model.ambient[1]),
                         static_cast<GLfloat>(world.light_model.ambient[2]), 1};
  glLightModelfv(GL_LIGHT_MODEL_AMBIENT, ga);
  glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, world.light_model.local_viewer ? GL_TRUE : GL_FALSE);
  glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, world.light_model.two_side ? GL_TRUE : GL_FALSE);
}

void set_material(const Material& m) {
  auto rgba = [](const Vec3& c) {
    return std::array<GLfloat, 4>{static_cast<GLfloat>(c[0]), static_cast<GLfloat>(c[1]),
                                  static_cast<GLfloat>(c[2]), 1};
  };
  glMaterialfv(GL_FRONT_AND_BACK, GL_AMBIENT, rgba(m.ambient).data());
  glMaterialfv(GL_FRONT_AND_BACK, GL_DIFFUSE, rgba(m.diffuse).data());
  glMaterialfv(GL_FRONT_AND_BACK, GL_SPECULAR, rgba(m.specular).data());
  glMaterialfv(GL_FRONT_AND_BACK, GL_EMISSION, rgba(m.emission).data());
  glMaterialf(GL_FRONT_AND_BACK, GL_SHININESS, static_cast<GLfloat>(m.shininess));
}

// What a session keeps between passes and frames, as a program of the era
// did: one GL texture per accumcl Texture (texels x 255 rounded into RGBA8,
// row 0 first: t = 0; GL_LINEAR without mipmaps, the texture's wraps), and
// one display list per primitive's geometry (glNewList(GL_COMPILE) of its
// glBegin(GL_TRIANGLES) ... glEnd, compiled on first use).
class Cache {
 public:
  Cache() = default;
  Cache(const Cache&) = delete;
  Cache& operator=(const Cache&) = delete;
  ~Cache() {
    for (auto& [tex, name] : textures_) glDeleteTextures(1, &name);
    for (auto& [key, list] : lists_) glDeleteLists(list.name, 1);
  }
  void bind(const Texture& tex) {
    auto it = textures_.find(&tex);
    if (it == textures_.end()) {
      GLuint name = 0;
      glGenTextures(1, &name);
      glBindTexture(GL_TEXTURE_2D, name);
      std::vector<std::uint8_t> bytes(tex.texels.size() * 4);
      for (std::size_t i = 0; i < tex.texels.size(); ++i)
        for (std::size_t c = 0; c < 4; ++c) {
          const float v = std::fmin(1.0f, std::fmax(0.0f, tex.texels[i][c]));
          bytes[i * 4 + c] = static_cast<std::uint8_t>(std::lround(v * 255.0f));
        }
      glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, tex.width, tex.height, 0, GL_RGBA, GL_UNSIGNED_BYTE, bytes.data());
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, tex.wrap_s == Wrap::Repeat ? GL_REPEAT : GL_CLAMP_TO_EDGE);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, tex.wrap_t == Wrap::Repeat ? GL_REPEAT : GL_CLAMP_TO_EDGE);
      check_gl("glTexImage2D");
      // Held alive, so that its address names it.
      it = textures_.emplace(&tex, name).first;
    }
    glBindTexture(GL_TEXTURE_2D, it->second);
  }
  // Calls the display list of `prim`'s geometry, compiling it first.
  void draw(const Primitive& prim, bool count, bool cw) {
    const Key key{prim.data.get(), prim.color, prim.lit, count, cw};
    auto it = lists_.find(key);
    if (it == lists_.end()) {
      const GLuint name = glGenLists(1);
      glNewList(name, GL_COMPILE);
      emit(prim, count, cw);
      glEndList();
      check_gl("glNewList");
      // The entry holds the data alive, so that its address names it.
      it = lists_.emplace(key, List{name, prim.data}).first;
    }
    glCallList(it->second.name);
  }

 private:
  struct Key {
    const MeshData* data;
    std::array<float, 4> color;
    bool lit, count, cw;
    bool operator<(const Key& o) const {
      return std::tie(data, color, lit, count, cw) < std::tie(o.data, o.color, o.lit, o.count, o.cw);
    }
  };
  struct List {
    GLuint name;
    std::shared_ptr<const MeshData> data;
  };
  std::map<const Texture*, GLuint> textures_;
  std::map<Key, List> lists_;

  // glNormal / glColor / glTexCoord / glVertex per vertex, in file order.
  static void emit(const Primitive& prim, bool count, bool cw) {
    const MeshData& d = *prim.data;
    const bool normals = d.normals.size() == d.positions.size();
    const bool colors = d.colors.size() == d.positions.size();
    const bool uvs = d.uvs.size() == d.positions.size();
    glBegin(GL_TRIANGLES);
    for (const auto& tri : d.triangles) {
      if (!normals && prim.lit && !count) {
        // No normals in the file: the face's, out of its front face
        // (docs/render.md): as the triangle winds, reversed for cw fronts.
        const auto& a = d.positions[tri[0]];
        const auto& b = d.positions[tri[cw ? 2 : 1]];
        const auto& c = d.positions[tri[cw ? 1 : 2]];
        const double u[3] = {double(b[0]) - a[0], double(b[1]) - a[1], double(b[2]) - a[2]};
        const double v[3] = {double(c[0]) - a[0], double(c[1]) - a[1], double(c[2]) - a[2]};
        glNormal3d(u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]);
      }
      for (std::size_t k = 0; k < 3; ++k) {
        const std::uint32_t i = tri[k];
        if (normals) glNormal3f(d.normals[i][0], d.normals[i][1], d.normals[i][2]);
        std::array<float, 4> c = prim.color;
        if (colors)
          for (std::size_t j = 0; j < 4; ++j) c[j] *= d.colors[i][j];
        if (count) c = {1.0f / 255.0f, 1.0f / 255.0f, 1.0f / 255.0f, 1.0f / 255.0f};
        glColor4f(c[0], c[1], c[2], c[3]);
        if (uvs) glTexCoord2f(d.uvs[i][0], d.uvs[i][1]);
        glVertex3f(d.positions[i][0], d.positions[i][1], d.positions[i][2]);
      }
    }
    glEnd();
  }
};

// Object to world of a glTF node at `seconds`: the parents' local matrices
// first, each T * R * S from its (animated) keys, through GL.
void multiply_node(const std::vector<GltfNode>& nodes, int node, double seconds) {
  if (node < 0) return;
  std::vector<int> chain;
  for (int n = node; n >= 0; n = nodes[static_cast<std::size_t>(n)].parent) chain.push_back(n);
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    const GltfNode& g = nodes[static_cast<std::size_t>(*it)];
    if (g.matrix) {
      glMultMatrixd(g.matrix->m.data());
      continue;
    }
    Vec3 t = g.translation, s = g.scale;
    Vec4 r = g.rotation;
    for (const AnimationChannel& ch : g.channels) {
      const std::vector<double> v = ch.evaluate(seconds);
      if (ch.path == AnimationChannel::Path::Translation) t = {v[0], v[1], v[2]};
      else if (ch.path == AnimationChannel::Path::Scale) s = {v[0], v[1], v[2]};
      else r = {v[0], v[1], v[2], v[3]};
    }
    glTranslated(t[0], t[1], t[2]);
    const std::array<double, 16> q = quaternion_matrix(r[0], r[1], r[2], r[3]);
    glMultMatrixd(q.data());
    glScaled(s[0], s[1], s[2]);
  }
}

bool g_count = false;  // mesa_coverage_count: every vertex in 1/255, no lighting or textures

// Draws one mesh under the current (view) modelview at time t.
void draw_mesh(const World& world, const MeshObject& mesh, double t, Cache& textures) {
  glFrontFace(mesh.front_face == FrontFace::Ccw ? GL_CCW : GL_CW);
  if (mesh.cull == FaceCull::None) {
    glDisable(GL_CULL_FACE);
  } else {
    glEnable(GL_CULL_FACE);
    glCullFace(mesh.cull == FaceCull::Back ? GL_BACK : mesh.cull == FaceCull::Front ? GL_FRONT : GL_FRONT_AND_BACK);
  }
  glShadeModel(mesh.shading == Shading::Smooth ? GL_SMOOTH : GL_FLAT);
  for (std::size_t p = 0; p < mesh.primitives.size(); ++p) {
    const Primitive& prim = mesh.primitives[p];
    if (!prim.data) continue;
    glPushMatrix();
    // model = T(translation + motion) * R(axis, turn at t) * R(rotation) * S(scale) [* node]
    const Vec3 off = mesh.motion.offset_at(t);
    glTranslated(mesh.translation[0] + off[0], mesh.translation[1] + off[1], mesh.translation[2] + off[2]);
    if (mesh.motion.angular_velocity != 0)
      glRotated(360.0 * mesh.motion.angular_velocity * t, mesh.motion.axis[0], mesh.motion.axis[1],
                mesh.motion.axis[2]);
    if (mesh.rotation_degrees != 0)
      glRotated(mesh.rotation_degrees, mesh.rotation_axis[0], mesh.rotation_axis[1], mesh.rotation_axis[2]);
    glScaled(mesh.scale[0], mesh.scale[1], mesh.scale[2]);
    if (mesh.nodes && prim.node >= 0) multiply_node(*mesh.nodes, prim.node, t / world.fps);

    if (g_count) {
      glDisable(GL_LIGHTING);
    } else if (prim.lit) {
      glEnable(GL_LIGHTING);
      set_material(prim.material);
    } else {
      glDisable(GL_LIGHTING);
    }
    if (prim.texture && !g_count) {
      glEnable(GL_TEXTURE_2D);
      textures.bind(*prim.texture);
      glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_MODULATE);
    } else {
      glDisable(GL_TEXTURE_2D);
    }
    textures.draw(prim, g_count, mesh.front_face == FrontFace::Cw);
    glPopMatrix();
  }
}

void setup(int width, int height, const std::array<float, 3>& background) {
  glViewport(0, 0, width, height);
  glDisable(GL_DITHER);
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDepthRange(0.0, 1.0);
  glClearDepth(1.0);
  glEnable(GL_NORMALIZE);
  glHint(GL_PERSPECTIVE_CORRECTION_HINT, GL_NICEST);
  glClearColor(background[0], background[1], background[2], 1.0f);
  glClearAccum(0, 0, 0, 0);
  glClear(GL_ACCUM_BUFFER_BIT);
  check_gl("setup");
}

void draw_pass(const World& world, int width, int height, const MesaPass& pass, Cache& textures) {
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  load_projection(world.camera, width, height, pass);  // leaves the modelview: lens translation
  multiply_view(world.camera, pass.t);
  set_lights(world);
  for (const MeshObject& mesh : world.meshes) draw_mesh(world, mesh, pass.t, textures);
  check_gl("draw");
}

}  // namespace

bool mesa_available(std::string* why) {
  try {
    Context ctx(4, 4);
    GLint accum = 0, depth = 0;
    glGetIntegerv(GL_ACCUM_RED_BITS, &accum);
    glGetIntegerv(GL_DEPTH_BITS, &depth);
    const char* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    const std::string name = renderer ? renderer : "";
    if (accum != 16 || depth != 24 || name.find("llvmpipe") == std::string::npos) {
      if (why)
        *why = "OSMesa gave " + name + " with " + std::to_string(accum) + " accumulation and " +
               std::to_string(depth) + " depth bits (want llvmpipe, 16 and 24)";
      return false;
    }
    return true;
  } catch (const std::exception& e) {
    if (why) *why = e.what();
    return false;
  }
}

struct MesaSession::Impl {
  Impl(int w, int h) : width(w), height(h), ctx(w, h) {}
  int width, height;
  Context ctx;
  Cache cache;  // destroyed before the context
  double seconds = 0;
};

MesaSession::MesaSession(int width, int height) : impl_(std::make_unique<Impl>(width, height)) {}
MesaSession::~MesaSession() = default;

MesaFrame MesaSession::render(const World& world, const std::array<float, 3>& background,
                              const std::vector<MesaPass>& passes) {
  Impl& s = *impl_;
  const auto t0 = std::chrono::steady_clock::now();
  setup(s.width, s.height, background);
  for (const MesaPass& pass : passes) {
    ::accumcl::testing::draw_pass(world, s.width, s.height, pass, s.cache);
    glAccum(GL_ACCUM, static_cast<GLfloat>(pass.weight));
  }
  glAccum(GL_RETURN, 1.0f);
  check_gl("glAccum");
  MesaFrame f = s.ctx.read();
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return f;
}

MesaFrame MesaSession::draw_pass(const World& world, const std::array<float, 3>& background, const MesaPass& pass) {
  Impl& s = *impl_;
  setup(s.width, s.height, background);
  ::accumcl::testing::draw_pass(world, s.width, s.height, pass, s.cache);
  return s.ctx.read();
}

MesaFrame MesaSession::coverage_count(const World& world, const MesaPass& pass) {
  Impl& s = *impl_;
  setup(s.width, s.height, {0, 0, 0});
  glDisable(GL_DEPTH_TEST);
  glEnable(GL_BLEND);
  glBlendFunc(GL_ONE, GL_ONE);
  g_count = true;
  try {
    ::accumcl::testing::draw_pass(world, s.width, s.height, pass, s.cache);
  } catch (...) {
    g_count = false;
    glDisable(GL_BLEND);
    throw;
  }
  g_count = false;
  glDisable(GL_BLEND);
  return s.ctx.read();
}

double MesaSession::last_render_seconds() const { return impl_->seconds; }

MesaFrame mesa_render(const World& world, int width, int height, const std::array<float, 3>& background,
                      const std::vector<MesaPass>& passes) {
  MesaSession s(width, height);
  return s.render(world, background, passes);
}

MesaFrame mesa_draw_pass(const World& world, int width, int height, const std::array<float, 3>& background,
                         const MesaPass& pass) {
  MesaSession s(width, height);
  return s.draw_pass(world, background, pass);
}

MesaFrame mesa_coverage_count(const World& world, int width, int height, const MesaPass& pass) {
  MesaSession s(width, height);
  return s.coverage_count(world, pass);
}

#else  // !ACCUMCL_HAVE_OSMESA

bool mesa_available(std::string* why) {
  if (why) *why = "built without OSMesa (install libosmesa6-dev and reconfigure)";
  return false;
}

struct MesaSession::Impl {};
MesaSession::MesaSession(int, int) { throw std::runtime_error("built without OSMesa"); }
MesaSession::~MesaSession() = default;
MesaFrame MesaSession::render(const World&, const std::array<float, 3>&, const std::vector<MesaPass>&) { return {}; }
MesaFrame MesaSession::draw_pass(const World&, const std::array<float, 3>&, const MesaPass&) { return {}; }
MesaFrame MesaSession::coverage_count(const World&, const MesaPass&) { return {}; }
double MesaSession::last_render_seconds() const { return 0; }

MesaFrame mesa_render(const World&, int, int, const std::array<float, 3>&, const std::vector<MesaPass>&) {
  throw std::runtime_error("built without OSMesa");
}
MesaFrame mesa_draw_pass(const World&, int, int, const std::array<float, 3>&, const MesaPass&) {
  throw std::runtime_error("built without OSMesa");
}
MesaFrame mesa_coverage_count(const World&, int, int, const MesaPass&) {
  throw std::runtime_error("built without OSMesa");
}

#endif

}  // namespace accumcl::testing
