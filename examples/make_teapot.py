#!/usr/bin/python3
"""The Utah teapot as a triangle mesh (Wavefront OBJ) for examples/teapot_3d.json
and the llvmpipe benchmark (tests/bench/mesh_vs_llvmpipe.sh).

Newell's 32 bicubic Bezier patches over 306 control points (public domain),
embedded below, evaluated on an n x n grid per patch: positions and the
surface's normal (the cross product of the two tangents; at a patch's
degenerate edge, the lid's knob and the bottom's centre, the mean of the
faces around the vertex). Vertices shared by neighbouring patches are welded,
triangles of zero area (at the poles) dropped, every patch's winding made to
agree with its neighbours' across shared edges and the whole turned so that
front faces (counter-clockwise, OpenGL's default) face outwards. The model is
turned from the data's z-up to y-up, its base on y = 0, about 3.2 units high
and 6 across (spout to handle).

  /usr/bin/python3 examples/make_teapot.py OUT.obj [--segments N]

N = 12 gives 9 120 triangles, N = 40 gives 102 080 (the benchmark's, a 7 MB file).
"""
import argparse
import sys

import numpy as np

# The Utah teapot: Martin Newell's 306 control points (x, y, z; z up), as published.
POINTS = """
1.4,0.0,2.4 1.4,-0.784,2.4 0.784,-1.4,2.4 0.0,-1.4,2.4 1.3375,0.0,2.53125 1.3375,-0.749,2.53125
0.749,-1.3375,2.53125 0.0,-1.3375,2.53125 1.4375,0.0,2.53125 1.4375,-0.805,2.53125 0.805,-1.4375,2.53125 0.0,-1.4375,2.53125
1.5,0.0,2.4 1.5,-0.84,2.4 0.84,-1.5,2.4 0.0,-1.5,2.4 -0.784,-1.4,2.4 -1.4,-0.784,2.4
-1.4,0.0,2.4 -0.749,-1.3375,2.53125 -1.3375,-0.749,2.53125 -1.3375,0.0,2.53125 -0.805,-1.4375,2.53125 -1.4375,-0.805,2.53125
-1.4375,0.0,2.53125 -0.84,-1.5,2.4 -1.5,-0.84,2.4 -1.5,0.0,2.4 -1.4,0.784,2.4 -0.784,1.4,2.4
0.0,1.4,2.4 -1.3375,0.749,2.53125 -0.749,1.3375,2.53125 0.0,1.3375,2.53125 -1.4375,0.805,2.53125 -0.805,1.4375,2.53125
0.0,1.4375,2.53125 -1.5,0.84,2.4 -0.84,1.5,2.4 0.0,1.5,2.4 0.784,1.4,2.4 1.4,0.784,2.4
0.749,1.3375,2.53125 1.3375,0.749,2.53125 0.805,1.4375,2.53125 1.4375,0.805,2.53125 0.84,1.5,2.4 1.5,0.84,2.4
1.75,0.0,1.875 1.75,-0.98,1.875 0.98,-1.75,1.875 0.0,-1.75,1.875 2.0,0.0,1.35 2.0,-1.12,1.35
1.12,-2.0,1.35 0.0,-2.0,1.35 2.0,0.0,0.9 2.0,-1.12,0.9 1.12,-2.0,0.9 0.0,-2.0,0.9
-0.98,-1.75,1.875 -1.75,-0.98,1.875 -1.75,0.0,1.875 -1.12,-2.0,1.35 -2.0,-1.12,1.35 -2.0,0.0,1.35
-1.12,-2.0,0.9 -2.0,-1.12,0.9 -2.0,0.0,0.9 -1.75,0.98,1.875 -0.98,1.75,1.875 0.0,1.75,1.875
-2.0,1.12,1.35 -1.12,2.0,1.35 0.0,2.0,1.35 -2.0,1.12,0.9 -1.12,2.0,0.9 0.0,2.0,0.9
0.98,1.75,1.875 1.75,0.98,1.875 1.12,2.0,1.35 2.0,1.12,1.35 1.12,2.0,0.9 2.0,1.12,0.9
2.0,0.0,0.45 2.0,-1.12,0.45 1.12,-2.0,0.45 0.0,-2.0,0.45 1.5,0.0,0.225 1.5,-0.84,0.225
0.84,-1.5,0.225 0.0,-1.5,0.225 1.5,0.0,0.15 1.5,-0.84,0.15 0.84,-1.5,0.15 0.0,-1.5,0.15
-1.12,-2.0,0.45 -2.0,-1.12,0.45 -2.0,0.0,0.45 -0.84,-1.5,0.225 -1.5,-0.84,0.225 -1.5,0.0,0.225
-0.84,-1.5,0.15 -1.5,-0.84,0.15 -1.5,0.0,0.15 -2.0,1.12,0.45 -1.12,2.0,0.45 0.0,2.0,0.45
-1.5,0.84,0.225 -0.84,1.5,0.225 0.0,1.5,0.225 -1.5,0.84,0.15 -0.84,1.5,0.15 0.0,1.5,0.15
1.12,2.0,0.45 2.0,1.12,0.45 0.84,1.5,0.225 1.5,0.84,0.225 0.84,1.5,0.15 1.5,0.84,0.15
-1.6,0.0,2.025 -1.6,-0.3,2.025 -1.5,-0.3,2.25 -1.5,0.0,2.25 -2.3,0.0,2.025 -2.3,-0.3,2.025
-2.5,-0.3,2.25 -2.5,0.0,2.25 -2.7,0.0,2.025 -2.7,-0.3,2.025 -3.0,-0.3,2.25 -3.0,0.0,2.25
-2.7,0.0,1.8 -2.7,-0.3,1.8 -3.0,-0.3,1.8 -3.0,0.0,1.8 -1.5,0.3,2.25 -1.6,0.3,2.025
-2.5,0.3,2.25 -2.3,0.3,2.025 -3.0,0.3,2.25 -2.7,0.3,2.025 -3.0,0.3,1.8 -2.7,0.3,1.8
-2.7,0.0,1.575 -2.7,-0.3,1.575 -3.0,-0.3,1.35 -3.0,0.0,1.35 -2.5,0.0,1.125 -2.5,-0.3,1.125
-2.65,-0.3,0.9375 -2.65,0.0,0.9375 -2.0,-0.3,0.9 -1.9,-0.3,0.6 -1.9,0.0,0.6 -3.0,0.3,1.35
-2.7,0.3,1.575 -2.65,0.3,0.9375 -2.5,0.3,1.125 -1.9,0.3,0.6 -2.0,0.3,0.9 1.7,0.0,1.425
1.7,-0.66,1.425 1.7,-0.66,0.6 1.7,0.0,0.6 2.6,0.0,1.425 2.6,-0.66,1.425 3.1,-0.66,0.825
3.1,0.0,0.825 2.3,0.0,2.1 2.3,-0.25,2.1 2.4,-0.25,2.025 2.4,0.0,2.025 2.7,0.0,2.4
2.7,-0.25,2.4 3.3,-0.25,2.4 3.3,0.0,2.4 1.7,0.66,0.6 1.7,0.66,1.425 3.1,0.66,0.825
2.6,0.66,1.425 2.4,0.25,2.025 2.3,0.25,2.1 3.3,0.25,2.4 2.7,0.25,2.4 2.8,0.0,2.475
2.8,-0.25,2.475 3.525,-0.25,2.49375 3.525,0.0,2.49375 2.9,0.0,2.475 2.9,-0.15,2.475 3.45,-0.15,2.5125
3.45,0.0,2.5125 2.8,0.0,2.4 2.8,-0.15,2.4 3.2,-0.15,2.4 3.2,0.0,2.4 3.525,0.25,2.49375
2.8,0.25,2.475 3.45,0.15,2.5125 2.9,0.15,2.475 3.2,0.15,2.4 2.8,0.15,2.4 0.0,0.0,3.15
0.0,-0.002,3.15 0.002,0.0,3.15 0.8,0.0,3.15 0.8,-0.45,3.15 0.45,-0.8,3.15 0.0,-0.8,3.15
0.0,0.0,2.85 0.2,0.0,2.7 0.2,-0.112,2.7 0.112,-0.2,2.7 0.0,-0.2,2.7 -0.002,0.0,3.15
-0.45,-0.8,3.15 -0.8,-0.45,3.15 -0.8,0.0,3.15 -0.112,-0.2,2.7 -0.2,-0.112,2.7 -0.2,0.0,2.7
0.0,0.002,3.15 -0.8,0.45,3.15 -0.45,0.8,3.15 0.0,0.8,3.15 -0.2,0.112,2.7 -0.112,0.2,2.7
0.0,0.2,2.7 0.45,0.8,3.15 0.8,0.45,3.15 0.112,0.2,2.7 0.2,0.112,2.7 0.4,0.0,2.55
0.4,-0.224,2.55 0.224,-0.4,2.55 0.0,-0.4,2.55 1.3,0.0,2.55 1.3,-0.728,2.55 0.728,-1.3,2.55
0.0,-1.3,2.55 1.3,0.0,2.4 1.3,-0.728,2.4 0.728,-1.3,2.4 0.0,-1.3,2.4 -0.224,-0.4,2.55
-0.4,-0.224,2.55 -0.4,0.0,2.55 -0.728,-1.3,2.55 -1.3,-0.728,2.55 -1.3,0.0,2.55 -0.728,-1.3,2.4
-1.3,-0.728,2.4 -1.3,0.0,2.4 -0.4,0.224,2.55 -0.224,0.4,2.55 0.0,0.4,2.55 -1.3,0.728,2.55
-0.728,1.3,2.55 0.0,1.3,2.55 -1.3,0.728,2.4 -0.728,1.3,2.4 0.0,1.3,2.4 0.224,0.4,2.55
0.4,0.224,2.55 0.728,1.3,2.55 1.3,0.728,2.55 0.728,1.3,2.4 1.3,0.728,2.4 0.0,0.0,0.0
1.5,0.0,0.15 1.5,0.84,0.15 0.84,1.5,0.15 0.0,1.5,0.15 1.5,0.0,0.075 1.5,0.84,0.075
0.84,1.5,0.075 0.0,1.5,0.075 1.425,0.0,0.0 1.425,0.798,0.0 0.798,1.425,0.0 0.0,1.425,0.0
-0.84,1.5,0.15 -1.5,0.84,0.15 -1.5,0.0,0.15 -0.84,1.5,0.075 -1.5,0.84,0.075 -1.5,0.0,0.075
-0.798,1.425,0.0 -1.425,0.798,0.0 -1.425,0.0,0.0 -1.5,-0.84,0.15 -0.84,-1.5,0.15 0.0,-1.5,0.15
-1.5,-0.84,0.075 -0.84,-1.5,0.075 0.0,-1.5,0.075 -1.425,-0.798,0.0 -0.798,-1.425,0.0 0.0,-1.425,0.0
0.84,-1.5,0.15 1.5,-0.84,0.15 0.84,-1.5,0.075 1.5,-0.84,0.075 0.798,-1.425,0.0 1.425,-0.798,0.0
"""

# Its 32 bicubic Bezier patches: 16 one-based indices into POINTS each (rim 4, body 8,
# handle 4, spout 4, lid 8, bottom 4).
PATCHES = """
1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16
4 17 18 19 8 20 21 22 12 23 24 25 16 26 27 28
19 29 30 31 22 32 33 34 25 35 36 37 28 38 39 40
31 41 42 1 34 43 44 5 37 45 46 9 40 47 48 13
13 14 15 16 49 50 51 52 53 54 55 56 57 58 59 60
16 26 27 28 52 61 62 63 56 64 65 66 60 67 68 69
28 38 39 40 63 70 71 72 66 73 74 75 69 76 77 78
40 47 48 13 72 79 80 49 75 81 82 53 78 83 84 57
57 58 59 60 85 86 87 88 89 90 91 92 93 94 95 96
60 67 68 69 88 97 98 99 92 100 101 102 96 103 104 105
69 76 77 78 99 106 107 108 102 109 110 111 105 112 113 114
78 83 84 57 108 115 116 85 111 117 118 89 114 119 120 93
121 122 123 124 125 126 127 128 129 130 131 132 133 134 135 136
124 137 138 121 128 139 140 125 132 141 142 129 136 143 144 133
133 134 135 136 145 146 147 148 149 150 151 152 69 153 154 155
136 143 144 133 148 156 157 145 152 158 159 149 155 160 161 69
162 163 164 165 166 167 168 169 170 171 172 173 174 175 176 177
165 178 179 162 169 180 181 166 173 182 183 170 177 184 185 174
174 175 176 177 186 187 188 189 190 191 192 193 194 195 196 197
177 184 185 174 189 198 199 186 193 200 201 190 197 202 203 194
204 204 204 204 207 208 209 210 211 211 211 211 212 213 214 215
204 204 204 204 210 217 218 219 211 211 211 211 215 220 221 222
204 204 204 204 219 224 225 226 211 211 211 211 222 227 228 229
204 204 204 204 226 230 231 207 211 211 211 211 229 232 233 212
212 213 214 215 234 235 236 237 238 239 240 241 242 243 244 245
215 220 221 222 237 246 247 248 241 249 250 251 245 252 253 254
222 227 228 229 248 255 256 257 251 258 259 260 254 261 262 263
229 232 233 212 257 264 265 234 260 266 267 238 263 268 269 242
270 270 270 270 279 280 281 282 275 276 277 278 271 272 273 274
270 270 270 270 282 289 290 291 278 286 287 288 274 283 284 285
270 270 270 270 291 298 299 300 288 295 296 297 285 292 293 294
270 270 270 270 300 305 306 279 297 303 304 275 294 301 302 271
"""


def control_points():
    pts = np.array([[float(c) for c in p.split(",")] for p in POINTS.split()])
    patches = np.array([int(i) for i in PATCHES.split()]).reshape(32, 4, 4) - 1
    assert pts.shape == (306, 3) and patches.max() == 305 and patches.min() == 0
    return pts, patches


def bernstein(t):
    s = 1.0 - t
    return np.stack([s ** 3, 3 * s * s * t, 3 * s * t * t, t ** 3], axis=-1)


def dbernstein(t):
    s = 1.0 - t
    return np.stack([-3 * s * s, 3 * s * s - 6 * s * t, 6 * s * t - 3 * t * t, 3 * t * t], axis=-1)


def tessellate(n):
    pts, patches = control_points()
    t = np.linspace(0.0, 1.0, n + 1)
    B, dB = bernstein(t), dbernstein(t)
    positions, normals, faces, owner = [], [], [], []
    for p, idx in enumerate(patches):
        G = pts[idx]  # 4 x 4 x 3
        P = np.einsum("ui,vj,ijk->uvk", B, B, G)
        Du = np.einsum("ui,vj,ijk->uvk", dB, B, G)
        Dv = np.einsum("ui,vj,ijk->uvk", B, dB, G)
        N = np.cross(Du, Dv)
        base = len(positions)
        positions.extend(P.reshape(-1, 3))
        normals.extend(N.reshape(-1, 3))
        at = lambda i, j: base + i * (n + 1) + j
        for i in range(n):
            for j in range(n):
                faces.append((at(i, j), at(i + 1, j), at(i + 1, j + 1)))
                faces.append((at(i, j), at(i + 1, j + 1), at(i, j + 1)))
                owner.extend((p, p))
    return np.array(positions), np.array(normals), np.array(faces), np.array(owner)


def weld(positions, eps=1e-6):
    keys = {}
    remap = np.empty(len(positions), dtype=np.int64)
    unique = []
    for i, q in enumerate(positions):
        k = tuple(np.round(q / eps).astype(np.int64))
        if k not in keys:
            keys[k] = len(unique)
            unique.append(q)
        remap[i] = keys[k]
    return np.array(unique), remap


def orient(faces, owner, npatch):
    """Flips whole patches so that each shared edge is walked once each way."""
    edges = {}
    for f, (a, b, c) in enumerate(faces):
        for u, v in ((a, b), (b, c), (c, a)):
            edges.setdefault((u, v), []).append(owner[f])
    # Patch adjacency: +1 when two patches walk a shared edge in opposite
    # directions (consistent), -1 when in the same one.
    rel = {}
    for (u, v), ps in edges.items():
        for q in edges.get((v, u), []):
            for p in ps:
                if p != q:
                    rel.setdefault((p, q), []).append(+1)
        for p in ps:
            for q in ps:
                if p < q:
                    rel.setdefault((p, q), []).append(-1)
                    rel.setdefault((q, p), []).append(-1)
    flip = [None] * npatch
    for start in range(npatch):
        if flip[start] is not None:
            continue
        flip[start] = False
        stack = [start]
        while stack:
            p = stack.pop()
            for q in range(npatch):
                r = rel.get((p, q))
                if not r or flip[q] is not None:
                    continue
                same = sum(r) > 0
                flip[q] = flip[p] if same else not flip[p]
                stack.append(q)
    return np.array(flip)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--segments", type=int, default=12, help="grid cells along each patch edge (default 12)")
    a = ap.parse_args()
    if not 2 <= a.segments <= 200:
        print("make_teapot.py: --segments: expected 2 to 200", file=sys.stderr)
        return 2
    pos, nrm, faces, owner = tessellate(a.segments)
    welded, remap = weld(pos)
    faces = remap[faces]
    # Zero-area triangles (two corners welded together at a pole) go.
    keep = (faces[:, 0] != faces[:, 1]) & (faces[:, 1] != faces[:, 2]) & (faces[:, 0] != faces[:, 2])
    flip = orient(faces[keep], owner[keep], 32)
    fl = flip[owner]
    faces[fl] = faces[fl][:, [0, 2, 1]]
    # The analytic normals follow the patch's own parametrisation: turn each
    # patch's to agree with its (possibly flipped) triangles.
    face_n = np.cross(welded[faces[:, 1]] - welded[faces[:, 0]], welded[faces[:, 2]] - welded[faces[:, 0]])
    # Whole model outwards: the signed volume (divergence theorem) positive.
    vol = np.einsum("ij,ij->i", welded[faces[keep][:, 0]], face_n[keep]).sum() / 6.0
    if vol < 0:
        faces = faces[:, [0, 2, 1]]
        face_n = -face_n
    # Per-vertex normals, per patch corner (the OBJ's vn): the analytic one,
    # signed to agree with the faces; where it vanishes, the mean of the faces.
    acc = np.zeros_like(nrm)
    # The unwelded index of each face corner: rebuild from the grid layout.
    n = a.segments
    per = (n + 1) * (n + 1)
    corner = []
    for p in range(32):
        base = p * per
        at = lambda i, j: base + i * (n + 1) + j
        for i in range(n):
            for j in range(n):
                corner.append((at(i, j), at(i + 1, j), at(i + 1, j + 1)))
                corner.append((at(i, j), at(i + 1, j + 1), at(i, j + 1)))
    corner = np.array(corner)
    corner[fl] = corner[fl][:, [0, 2, 1]]
    if vol < 0:
        corner = corner[:, [0, 2, 1]]
    for k in range(3):
        np.add.at(acc, corner[keep][:, k], face_n[keep])
    sign = np.sign(np.einsum("ij,ij->i", nrm, acc))
    vn = nrm * sign[:, None]
    small = np.linalg.norm(nrm, axis=1) < 1e-9 * max(1.0, np.abs(nrm).max())
    vn[small] = acc[small]
    vn /= np.maximum(np.linalg.norm(vn, axis=1, keepdims=True), 1e-30)
    # z-up to y-up: (x, y, z) -> (x, z, -y).
    P = np.stack([welded[:, 0], welded[:, 2], -welded[:, 1]], axis=1)
    N = np.stack([vn[:, 0], vn[:, 2], -vn[:, 1]], axis=1)
    F = faces[keep]
    C = corner[keep]
    with open(a.out, "w") as f:
        f.write("# Utah teapot (Newell's patches), %d segments per patch edge: %d triangles\n" % (n, len(F)))
        f.write("".join("v %.6f %.6f %.6f\n" % tuple(q) for q in P))
        f.write("".join("vn %.5f %.5f %.5f\n" % tuple(q) for q in N))
        f.write("".join("f %d//%d %d//%d %d//%d\n" % (t[0] + 1, c[0] + 1, t[1] + 1, c[1] + 1, t[2] + 1, c[2] + 1)
                        for t, c in zip(F, C)))
    print("%s: %d vertices, %d triangles" % (a.out, len(P), len(F)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
