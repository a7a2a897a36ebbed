#!/usr/bin/python3
"""Writes the images of the culling scenes (examples/sprite_1080p.json,
examples/fence_objects_1080p.json): photo_1080p.png, a 1920 x 1080
photograph-like landscape (sky, a ridge, textured ground from smooth value
noise), and ball_64.png, a 64 x 64 shaded ball with alpha. Deterministic
(seeded); needs numpy only.  Usage: make_culling_images.py [DIR]"""
import struct
import sys
import zlib

import numpy as np


def write_png(path, a):
    h, w, c = a.shape
    raw = b''.join(b'\x00' + a[y].tobytes() for y in range(h))

    def chunk(tag, data):
        return struct.pack('>I', len(data)) + tag + data + struct.pack('>I', zlib.crc32(tag + data) & 0xffffffff)
    colour_type = {3: 2, 4: 6}[c]
    with open(path, 'wb') as f:
        f.write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, colour_type, 0, 0, 0))
                + chunk(b'IDAT', zlib.compress(raw, 9)) + chunk(b'IEND', b''))


def main(out):
    rng = np.random.default_rng(1)
    W, H = 1920, 1080
    y, x = np.mgrid[0:H, 0:W].astype(np.float64)

    def smooth_noise(cell):
        g = rng.random((H // cell + 2, W // cell + 2))
        fy, fx = y / cell, x / cell
        iy, ix = fy.astype(int), fx.astype(int)
        ty, tx = fy - iy, fx - ix
        ty, tx = ty * ty * (3 - 2 * ty), tx * tx * (3 - 2 * tx)
        return (g[iy, ix] * (1 - tx) * (1 - ty) + g[iy, ix + 1] * tx * (1 - ty) +
                g[iy + 1, ix] * (1 - tx) * ty + g[iy + 1, ix + 1] * tx * ty)
    tex = sum(smooth_noise(c) / (i + 1) for i, c in enumerate([240, 96, 40, 16]))
    tex = (tex - tex.min()) / (tex.max() - tex.min())
    sky = np.stack([0.35 + 0.3 * y / H, 0.55 + 0.25 * y / H, 0.9 - 0.2 * y / H], -1)
    ridge = 620 + 90 * np.sin(x / 260) + 40 * np.sin(x / 83 + 1) + 60 * (smooth_noise(180) - 0.5)
    ground = np.stack([0.25 + 0.35 * tex, 0.35 + 0.3 * tex, 0.15 + 0.15 * tex], -1)
    img = np.clip(np.where((y > ridge)[..., None], ground, sky + 0.08 * (tex[..., None] - 0.5)), 0, 1)
    write_png(out + '/photo_1080p.png', (img * 255 + 0.5).astype(np.uint8))

    s = 64
    yy, xx = np.mgrid[0:s, 0:s] + 0.5
    alpha = np.clip(30 - np.hypot(xx - 32, yy - 32), 0, 1)
    shade = np.clip(1.2 - np.hypot(xx - 24, yy - 22) / 30, 0, 1)
    ball = np.stack([0.95 * shade + 0.05, 0.45 * shade, 0.1 + 0.1 * shade, alpha], -1)
    ball[(xx.astype(int) // 8 + yy.astype(int) // 8) % 2 == 0, 1] += 0.3
    write_png(out + '/ball_64.png', (np.clip(ball, 0, 1) * 255 + 0.5).astype(np.uint8))


if __name__ == '__main__':
    main(sys.argv[1] if len(sys.argv) > 1 else '.')
