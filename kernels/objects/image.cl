// image (host/include/accumcl/objects/sprite.hpp): the nearest texel of the
// sprite in its local frame, blended over c by its alpha.
inline float4 image_shade(RECORD_SPACE const ObjectRecord* rec, __global const float2* points,
                          __global const float* texels, float x, float y, float4 c) {
  RECORD_SPACE const ImageRecord* r = &rec->u.image;
  const float dx = x - r->cx, dy = y - r->cy;
  const float w = r->width, h = r->height;
  const float lx = (dx * r->cos_a + dy * r->sin_a) + 0.5f * w;
  const float ly = (dy * r->cos_a - dx * r->sin_a) + 0.5f * h;
  if (lx >= 0.0f && ly >= 0.0f && lx < w && ly < h) {
    const int ch = (int)r->channels;
    const int iw = (int)w, ih = (int)h;
    const int tx = min((int)lx, iw - 1), ty = min((int)ly, ih - 1);
    __global const float* t = texels + r->first_texel + (ty * iw + tx) * ch;
    float4 tc;
    float alpha = 1.0f;
    if (ch <= 2) {
      tc = (float4)(t[0], t[0], t[0], 1.0f);
      if (ch == 2) alpha = t[1];
    } else {
      tc = (float4)(t[0], t[1], t[2], 1.0f);
      if (ch == 4) alpha = t[3];
    }
    c = c * (1.0f - alpha) + tc * alpha;
  }
  return c;
}

inline void image_advance(__private ObjectRecord* rec, __global const MotionRecord* m, float dt) {
  __private ImageRecord* r = &rec->u.image;
  advance_centre_and_turn(&r->cx, &r->cy, &r->cos_a, &r->sin_a, m, dt);
}
