#!/usr/bin/python3
"""The picket fence of the paper's Figure 5 as a 3D model (Wavefront OBJ) for
examples/fence_3d.json: white pickets, boards with pointed tops, standing in
a row along x in the plane z = -4 (their fronts), seen from a car that drives
along the fence (the camera's motion in fence_3d.json).

Default: 80 pickets from x = -4, a period of 0.15 scene units with boards
half as wide (0.075: the 2D fence's duty 0.5), 1 unit high from y = -0.5 plus
a 0.06 point, 0.03 thick. Each board is a closed prism, counter-clockwise
outwards, one normal per face (flat, as painted wood), so its sides show in
perspective away from the frame's centre.

  /usr/bin/python3 examples/make_fence_3d.py OUT.obj [--pickets N] [--period P]
"""
import argparse
import sys


def picket(x0, width, bottom, height, point, z_front, thickness):
    """Vertices and faces (as vertex-index loops, counter-clockwise seen
    from outside) of one board."""
    x1 = x0 + width
    xm = 0.5 * (x0 + x1)
    top = bottom + height
    zf, zb = z_front, z_front - thickness
    outline = [(x0, bottom), (x1, bottom), (x1, top), (xm, top + point), (x0, top)]  # counter-clockwise in x-y
    front = [(x, y, zf) for x, y in outline]
    back = [(x, y, zb) for x, y in outline]
    verts = front + back
    n = len(outline)
    faces = [list(range(n)), [n + i for i in reversed(range(n))]]  # front (+z), back (-z)
    for i in range(n):
        j = (i + 1) % n
        faces.append([i, n + i, n + j, j])  # the side between outline edge i -> j
    return verts, faces


def normal(vs):
    # Newell's method: the polygon's normal from its vertex loop.
    nx = ny = nz = 0.0
    for i in range(len(vs)):
        x0, y0, z0 = vs[i]
        x1, y1, z1 = vs[(i + 1) % len(vs)]
        nx += (y0 - y1) * (z0 + z1)
        ny += (z0 - z1) * (x0 + x1)
        nz += (x0 - x1) * (y0 + y1)
    length = (nx * nx + ny * ny + nz * nz) ** 0.5
    return nx / length, ny / length, nz / length


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("out")
    ap.add_argument("--pickets", type=int, default=80)
    ap.add_argument("--period", type=float, default=0.15)
    ap.add_argument("--start", type=float, default=-4.0, help="x of the first picket's left edge")
    a = ap.parse_args()
    if not 1 <= a.pickets <= 100000 or not a.period > 0:
        print("make_fence_3d.py: --pickets 1 to 100000 and --period > 0", file=sys.stderr)
        return 2
    lines = ["# Picket fence: %d pickets, period %g\n" % (a.pickets, a.period)]
    normals = []
    nv = 0
    body = []
    for k in range(a.pickets):
        verts, faces = picket(a.start + k * a.period, 0.5 * a.period, -0.5, 1.0, 0.06, -4.0, 0.03)
        lines.extend("v %.6f %.6f %.6f\n" % v for v in verts)
        for f in faces:
            normals.append(normal([verts[i] for i in f]))
            vn = len(normals)
            # Fan-triangulate the (convex) face.
            for i in range(1, len(f) - 1):
                body.append("f %d//%d %d//%d %d//%d\n" % (nv + f[0] + 1, vn, nv + f[i] + 1, vn, nv + f[i + 1] + 1, vn))
        nv += len(verts)
    lines.extend("vn %.6f %.6f %.6f\n" % n for n in normals)
    lines.extend(body)
    with open(a.out, "w") as out:
        out.writelines(lines)
    print("%s: %d pickets, %d vertices, %d triangles" % (a.out, a.pickets, nv, len(body)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
