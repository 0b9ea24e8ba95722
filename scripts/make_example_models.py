#!/usr/bin/env python3
"""Writes the OBJ/MTL models of examples/models/ (run from the repository root).

The models are committed; this script documents how they were made and regenerates them:
  python3 scripts/make_example_models.py
"""
import math
import os

OUT = os.path.join("examples", "models")


def uv_sphere(cx, cy, cz, r, stacks=48, slices=96):
    """Vertices, normals and quad/triangle faces of a smooth UV sphere."""
    v, n, faces = [], [], []
    for i in range(stacks + 1):
        th = math.pi * i / stacks
        for j in range(slices):
            ph = 2 * math.pi * j / slices
            nx, ny, nz = math.sin(th) * math.cos(ph), math.cos(th), math.sin(th) * math.sin(ph)
            v.append((cx + r * nx, cy + r * ny, cz + r * nz))
            n.append((nx, ny, nz))
    for i in range(stacks):
        for j in range(slices):
            a = i * slices + j
            b = i * slices + (j + 1) % slices
            c = (i + 1) * slices + (j + 1) % slices
            d = (i + 1) * slices + j
            if i == 0:
                faces.append((a, c, d))
            elif i == stacks - 1:
                faces.append((a, b, c))
            else:
                faces.append((a, b, c, d))
    return v, n, faces


def write_obj(name, mtl, groups):
    """groups: list of (group name, material, verts, normals or None, faces)."""
    path = os.path.join(OUT, name)
    with open(path, "w") as f:
        f.write("# clshade example model, written by scripts/make_example_models.py\n")
        f.write(f"mtllib {mtl}\n")
        vbase, nbase = 1, 1
        for gname, mat, verts, norms, faces in groups:
            f.write(f"o {gname}\n")
            for p in verts:
                f.write("v %.6f %.6f %.6f\n" % p)
            if norms:
                for q in norms:
                    f.write("vn %.6f %.6f %.6f\n" % q)
            f.write(f"usemtl {mat}\n")
            for face in faces:
                if norms:
                    f.write("f " + " ".join(f"{vbase + k}//{nbase + k}" for k in face) + "\n")
                else:
                    f.write("f " + " ".join(f"{vbase + k}" for k in face) + "\n")
            vbase += len(verts)
            nbase += len(norms) if norms else 0


def write_mtl(name, materials):
    with open(os.path.join(OUT, name), "w") as f:
        f.write("# clshade example materials, written by scripts/make_example_models.py\n")
        for m in materials:
            f.write(f"\nnewmtl {m['name']}\n")
            for key in ("Ka", "Kd", "Ks", "Ke"):
                if key in m:
                    f.write(f"{key} %.4f %.4f %.4f\n" % m[key])
            f.write(f"Ns {m.get('Ns', 1)}\n")
            f.write(f"illum {m.get('illum', 2)}\n")


def lecture_spheres():
    """The lecture's figure: a row of five spheres, specular exponents 3, 5, 10, 27, 200."""
    exps = [3, 5, 10, 27, 200]
    groups, mats = [], []
    for k, ns in enumerate(exps):
        v, n, faces = uv_sphere(-2.4 + 1.2 * k, 0.0, 0.0, 0.5)
        groups.append((f"sphere_ns{ns}", f"red ns {ns}", v, n, faces))
        mats.append({"name": f"red ns {ns}", "Ka": (0.6, 0.08, 0.08), "Kd": (0.6, 0.08, 0.08),
                     "Ks": (0.5, 0.5, 0.5), "Ns": ns})
    write_mtl("lecture_spheres.mtl", mats)
    write_obj("lecture_spheres.obj", "lecture_spheres.mtl", groups)


def box(cx, cy, cz, sx, sy, sz):
    """A box with flat faces (no vn): each face is a quad."""
    v = [(cx + sx * x, cy + sy * y, cz + sz * z) for x in (-1, 1) for y in (-1, 1) for z in (-1, 1)]
    faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    return v, faces


def showroom():
    """A floor, a back wall, spheres and boxes of several materials, for the three light types."""
    groups = []
    floor = [(-6, 0, -5), (6, 0, -5), (6, 0, 5), (-6, 0, 5)]
    groups.append(("floor", "floor", floor, [(0, 1, 0)] * 4, [(0, 3, 2, 1)]))
    wall = [(-6, 0, -3), (6, 0, -3), (6, 5, -3), (-6, 5, -3)]
    groups.append(("wall", "wall", wall, [(0, 0, 1)] * 4, [(0, 1, 2, 3)]))
    v, n, f = uv_sphere(-1.6, 0.8, 0.0, 0.8)
    groups.append(("gold_sphere", "gold", v, n, f))
    v, n, f = uv_sphere(1.5, 0.6, 0.6, 0.6)
    groups.append(("blue_sphere", "blue plastic", v, n, f))
    v, f = box(0.2, 0.45, -1.2, 0.45, 0.45, 0.45)
    groups.append(("crate", "matte green", v, None, f))
    v, n, f = uv_sphere(0.1, 0.35, 1.3, 0.35, 24, 48)
    groups.append(("lamp", "glow", v, n, f))
    mats = [
        {"name": "floor", "Ka": (0.5, 0.5, 0.5), "Kd": (0.55, 0.5, 0.45), "Ks": (0.1, 0.1, 0.1), "Ns": 20},
        {"name": "wall", "Ka": (0.4, 0.4, 0.45), "Kd": (0.45, 0.45, 0.5), "Ns": 1, "illum": 1},
        {"name": "gold", "Ka": (0.3, 0.2, 0.05), "Kd": (0.6, 0.45, 0.1), "Ks": (0.8, 0.7, 0.4), "Ns": 60},
        {"name": "blue plastic", "Ka": (0.05, 0.1, 0.3), "Kd": (0.1, 0.2, 0.7), "Ks": (0.6, 0.6, 0.6), "Ns": 250},
        {"name": "matte green", "Ka": (0.1, 0.3, 0.1), "Kd": (0.2, 0.55, 0.2), "Ns": 1, "illum": 1},
        {"name": "glow", "Kd": (1.0, 0.85, 0.5), "Ke": (1.0, 0.85, 0.5), "illum": 0},
    ]
    write_mtl("showroom.mtl", mats)
    write_obj("showroom.obj", "showroom.mtl", groups)


if __name__ == "__main__":
    os.makedirs(OUT, exist_ok=True)
    lecture_spheres()
    showroom()
