#include "mesh_lighting.hpp"

#include <cmath>

namespace accumcl::detail {
namespace {

constexpr double kPi = 3.14159265358979323846;

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

Vec3 normalized(const Vec3& v) {
  const double len = std::sqrt(dot(v, v));
  if (!(len > 0)) return {0, 0, 0};
  return {v[0] / len, v[1] / len, v[2] / len};
}

Vec3 times(const Vec3& a, const Vec3& b) { return {a[0] * b[0], a[1] * b[1], a[2] * b[2]}; }

// NaN goes to 0, as an out-of-range value to the nearer end.
float clamp01(double x) { return x > 0 ? (x < 1 ? static_cast<float>(x) : 1.0f) : 0.0f; }

}  // namespace

Lighting prepare_lighting(const World& world, const Material& material, const Mat4& view) {
  Lighting out;
  const Vec3& global = world.light_model.ambient;
  for (int c = 0; c < 3; ++c) out.base[c] = material.emission[c] + material.ambient[c] * global[c];
  out.shininess = material.shininess;
  out.local_viewer = world.light_model.local_viewer;
  for (const Light& light : world.lights) {
    if (out.count == kMaxLights) break;  // the loader refuses more
    EyeLight& e = out.lights[out.count++];
    const Vec4 p = view * light.position;
    e.positional = light.position[3] != 0;
    if (e.positional) {
      e.position = {p[0] / p[3], p[1] / p[3], p[2] / p[3]};
    } else {
      e.direction = normalized({p[0], p[1], p[2]});
    }
    e.ambient = times(material.ambient, light.ambient);
    e.diffuse = times(material.diffuse, light.diffuse);
    e.specular = times(material.specular, light.specular);
    e.spot = light.spot_cutoff != 180;
    if (e.spot) {
      // GL transforms the spot direction by the modelview's upper 3 x 3.
      const Vec4 d = view * Vec4{light.spot_direction[0], light.spot_direction[1],
                                 light.spot_direction[2], 0};
      e.spot_direction = normalized({d[0], d[1], d[2]});
      e.spot_exponent = light.spot_exponent;
      e.cos_cutoff = std::cos(light.spot_cutoff * kPi / 180);
    }
    e.k0 = light.constant_attenuation;
    e.k1 = light.linear_attenuation;
    e.k2 = light.quadratic_attenuation;
  }
  return out;
}

std::array<float, 3> light_vertex(const Lighting& lighting, const Vec3& p, const Vec3& n) {
  Vec3 c = lighting.base;
  Vec3 to_eye{0, 0, 1};
  if (lighting.local_viewer) to_eye = normalized({-p[0], -p[1], -p[2]});
  for (int i = 0; i < lighting.count; ++i) {
    const EyeLight& e = lighting.lights[i];
    Vec3 to_light = e.direction;  // VP_pli, unit
    double factor = 1;            // attenuation * spot
    if (e.positional) {
      const Vec3 d{e.position[0] - p[0], e.position[1] - p[1], e.position[2] - p[2]};
      const double dist = std::sqrt(dot(d, d));
      to_light = normalized(d);
      factor = 1 / (e.k0 + e.k1 * dist + e.k2 * dist * dist);
    }
    if (e.spot) {
      // P_pli V (light to vertex) against the spot direction.
      const double s = -dot(to_light, e.spot_direction);
      factor *= s >= e.cos_cutoff ? std::pow(std::fmax(s, 0.0), e.spot_exponent) : 0.0;
    }
    if (factor == 0) continue;
    const double nl = dot(n, to_light);
    const double diffuse = std::fmax(nl, 0.0);
    double specular = 0;
    if (nl > 0) {
      const Vec3 h = normalized(
          {to_light[0] + to_eye[0], to_light[1] + to_eye[1], to_light[2] + to_eye[2]});
      specular = std::pow(std::fmax(dot(n, h), 0.0), lighting.shininess);
    }
    for (int k = 0; k < 3; ++k)
      c[k] += factor * (e.ambient[k] + diffuse * e.diffuse[k] + specular * e.specular[k]);
  }
  return {clamp01(c[0]), clamp01(c[1]), clamp01(c[2])};
}

}  // namespace accumcl::detail
