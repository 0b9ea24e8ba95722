#!/usr/bin/env python3
"""Writes env_spheres.obj/.mtl: the model of the examples/env_*.json scenes (docs/environment.md).

Three UV spheres (matte, plastic, glossy) on a square floor. Run from this folder:
    python3 env_make_model.py
"""
import math

SPHERES = [  # centre x, radius, material
    (-1.25, 0.55, "matte"),
    (0.0, 0.55, "plastic"),
    (1.25, 0.55, "glossy"),
]
RINGS, SEGMENTS = 24, 48
MATERIALS = """# clshade example materials for the environment-light scenes (env_make_model.py)

newmtl matte
Kd 0.80 0.80 0.80
Ks 0 0 0
Ns 1
illum 2

newmtl plastic
Kd 0.70 0.25 0.15
Ks 0.05 0.05 0.05
Ns 30
illum 2

newmtl glossy
Kd 0.10 0.15 0.30
Ks 0.60 0.60 0.60
Ns 200
illum 2

newmtl floor
Kd 0.45 0.45 0.42
Ks 0 0 0
Ns 1
illum 2
"""


def main():
    v, vn, faces = [], [], []
    for cx, r, mat in SPHERES:
        base = len(v)
        for i in range(RINGS + 1):
            th = math.pi * i / RINGS
            for j in range(SEGMENTS):
                ph = 2 * math.pi * j / SEGMENTS
                n = (math.sin(th) * math.cos(ph), math.cos(th), math.sin(th) * math.sin(ph))
                v.append((cx + r * n[0], r + r * n[1], r * n[2]))
                vn.append(n)
        tris = []
        for i in range(RINGS):
            for j in range(SEGMENTS):
                a = base + i * SEGMENTS + j
                b = base + i * SEGMENTS + (j + 1) % SEGMENTS
                c, d = a + SEGMENTS, b + SEGMENTS
                if i > 0:
                    tris.append((a, b, c))
                if i < RINGS - 1:
                    tris.append((b, d, c))
        faces.append((mat, tris))
    base = len(v)
    for x, z in ((-2.4, -1.6), (2.4, -1.6), (2.4, 1.6), (-2.4, 1.6)):
        v.append((x, 0.0, z))
        vn.append((0.0, 1.0, 0.0))
    faces.append(("floor", [(base, base + 2, base + 1), (base, base + 3, base + 2)]))
    with open("env_spheres.mtl", "w") as f:
        f.write(MATERIALS)
    with open("env_spheres.obj", "w") as f:
        f.write("# clshade example model for the environment-light scenes (env_make_model.py)\n")
        f.write("mtllib env_spheres.mtl\n")
        for p in v:
            f.write("v %.6f %.6f %.6f\n" % p)
        for n in vn:
            f.write("vn %.6f %.6f %.6f\n" % n)
        for mat, tris in faces:
            f.write("usemtl %s\n" % mat)
            for t in tris:
                f.write("f %s\n" % " ".join("%d//%d" % (i + 1, i + 1) for i in t))


if __name__ == "__main__":
    main()
