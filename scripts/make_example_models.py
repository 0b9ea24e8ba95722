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


def area_room():
    """The lecture's figure under an area light: a room (floor, ceiling, back and side walls; the
    front is open behind the camera) with the lecture's five spheres (Ns 3, 5, 10, 27, 200) on a
    table, for examples/area_room.json's ceiling panel."""
    groups = []

    def quad(name, mat, corners, normal):
        groups.append((name, mat, corners, [normal] * 4, [(0, 1, 2, 3)]))

    quad("floor", "floor", [(-3, 0, -3), (-3, 0, 6), (3, 0, 6), (3, 0, -3)], (0, 1, 0))
    quad("ceiling", "ceiling", [(-3, 3, -3), (3, 3, -3), (3, 3, 6), (-3, 3, 6)], (0, -1, 0))
    quad("back_wall", "wall", [(-3, 0, -3), (3, 0, -3), (3, 3, -3), (-3, 3, -3)], (0, 0, 1))
    quad("left_wall", "wall", [(-3, 0, -3), (-3, 3, -3), (-3, 3, 6), (-3, 0, 6)], (1, 0, 0))
    quad("right_wall", "wall", [(3, 0, -3), (3, 0, 6), (3, 3, 6), (3, 3, -3)], (-1, 0, 0))
    v, f = box(0.0, 0.62, 0.0, 2.3, 0.04, 0.7)
    groups.append(("table_top", "table", v, None, f))
    for k, (x, z) in enumerate([(-2.15, -0.55), (2.15, -0.55), (-2.15, 0.55), (2.15, 0.55)]):
        v, f = box(x, 0.29, z, 0.05, 0.29, 0.05)
        groups.append((f"table_leg{k}", "table", v, None, f))
    mats = [
        {"name": "floor", "Ka": (0.35, 0.33, 0.3), "Kd": (0.35, 0.33, 0.3), "Ks": (0.25, 0.25, 0.25),
         "Ns": 40},
        {"name": "ceiling", "Ka": (0.7, 0.7, 0.7), "Kd": (0.7, 0.7, 0.7), "Ns": 1, "illum": 1},
        {"name": "wall", "Ka": (0.55, 0.55, 0.6), "Kd": (0.55, 0.55, 0.6), "Ns": 1, "illum": 1},
        {"name": "table", "Ka": (0.35, 0.22, 0.12), "Kd": (0.35, 0.22, 0.12), "Ks": (0.15, 0.15, 0.15),
         "Ns": 12},
    ]
    for k, ns in enumerate([3, 5, 10, 27, 200]):
        v, n, faces = uv_sphere(-1.6 + 0.8 * k, 0.96, 0.0, 0.3, 32, 64)
        groups.append((f"sphere_ns{ns}", f"red ns {ns}", v, n, faces))
        mats.append({"name": f"red ns {ns}", "Ka": (0.6, 0.08, 0.08), "Kd": (0.6, 0.08, 0.08),
                     "Ks": (0.5, 0.5, 0.5), "Ns": ns})
    write_mtl("area_room.mtl", mats)
    write_obj("area_room.obj", "area_room.mtl", groups)


def write_png(name, width, height, pixel):
    """An 8-bit RGB PNG; pixel(x, y) gives (r, g, b) in 0..255, row 0 at the top."""
    import struct
    import zlib

    rows = b"".join(
        b"\x00" + bytes(c for x in range(width) for c in pixel(x, y)) for y in range(height)
    )

    def chunk(kind, data):
        body = kind + data
        return struct.pack(">I", len(data)) + body + struct.pack(">I", zlib.crc32(body) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(rows, 9)) + chunk(b"IEND", b"")
    with open(os.path.join(OUT, name), "wb") as f:
        f.write(png)


def write_textured_obj(name, mtl, groups):
    """groups: list of (group name, material, verts, normals, texcoords, faces); a face corner is
    one index into all three lists."""
    with open(os.path.join(OUT, name), "w") as f:
        f.write("# clshade example model, written by scripts/make_example_models.py\n")
        f.write(f"mtllib {mtl}\n")
        base = 1
        for gname, mat, verts, norms, uvs, faces in groups:
            f.write(f"o {gname}\n")
            for p in verts:
                f.write("v %.6f %.6f %.6f\n" % p)
            for q in norms:
                f.write("vn %.6f %.6f %.6f\n" % q)
            for t in uvs:
                f.write("vt %.6f %.6f\n" % t)
            f.write(f"usemtl {mat}\n")
            for face in faces:
                f.write("f " + " ".join(f"{base + k}/{base + k}/{base + k}" for k in face) + "\n")
            base += len(verts)


def textured():
    """Issue 14's example: a checkerboard floor reaching the horizon (where anisotropic filtering
    shows), a textured globe and a textured crate, with their generated textures (small PNGs)."""
    # The floor: 400 × 400 units, one checker tile (8 × 8 squares) every 4 units.
    half = 200.0
    floor_v = [(-half, 0, -half), (half, 0, -half), (half, 0, half), (-half, 0, half)]
    floor_uv = [(x / 4.0, -z / 4.0) for x, _, z in floor_v]
    floor = ("floor", "checker", floor_v, [(0, 1, 0)] * 4, floor_uv, [(0, 3, 2, 1)])
    # The globe: a UV sphere, u around (+X toward −Z), v from the south pole up.
    stacks, slices = 32, 64
    gv, gn, gt, gf = [], [], [], []
    cx, cy, cz, r = -1.2, 1.0, 0.0, 1.0
    for i in range(stacks + 1):
        th = math.pi * i / stacks
        for j in range(slices + 1):  # a seam column repeated with u = 1
            ph = 2 * math.pi * j / slices
            nx, ny, nz = math.sin(th) * math.cos(ph), math.cos(th), -math.sin(th) * math.sin(ph)
            gv.append((cx + r * nx, cy + r * ny, cz + r * nz))
            gn.append((nx, ny, nz))
            gt.append((j / slices, 1.0 - i / stacks))
    for i in range(stacks):
        for j in range(slices):
            a = i * (slices + 1) + j
            b, c, d = a + 1, a + slices + 2, a + slices + 1
            gf.append((a, d, c, b))
    globe = ("globe", "globe", gv, gn, gt, gf)
    # The crate: a cube, each face the whole texture.
    bx, by, bz, h = 1.4, 0.6, 0.4, 0.6
    cv, cn, ct, cf = [], [], [], []
    axes = [((1, 0, 0), (0, 0, -1), (0, 1, 0)), ((-1, 0, 0), (0, 0, 1), (0, 1, 0)),
            ((0, 1, 0), (1, 0, 0), (0, 0, -1)), ((0, -1, 0), (1, 0, 0), (0, 0, 1)),
            ((0, 0, 1), (1, 0, 0), (0, 1, 0)), ((0, 0, -1), (-1, 0, 0), (0, 1, 0))]
    for n, u, w in axes:
        k = len(cv)
        for su, sw in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            cv.append(tuple((bx, by, bz)[i] + h * (n[i] + su * u[i] + sw * w[i]) for i in range(3)))
            cn.append(n)
            ct.append(((su + 1) / 2, (sw + 1) / 2))
        cf.append((k, k + 1, k + 2, k + 3))
    crate = ("crate", "crate", cv, cn, ct, cf)
    # A fence behind them: one quad whose map_d cuts out the gaps between the slats.
    fv = [(-3.5, 0, -2.5), (3.5, 0, -2.5), (3.5, 1.6, -2.5), (-3.5, 1.6, -2.5)]
    fence = ("fence", "fence", fv, [(0, 0, 1)] * 4, [(0, 0), (7, 0), (7, 1), (0, 1)], [(0, 1, 2, 3)])
    write_textured_obj("textured.obj", "textured.mtl", [floor, globe, crate, fence])
    with open(os.path.join(OUT, "textured.mtl"), "w") as f:
        f.write("# clshade example materials (issue 14), written by scripts/make_example_models.py\n")
        f.write("\nnewmtl checker\nKa 1 1 1\nKd 0.8 0.8 0.8\nKs 0.25 0.25 0.25\nNs 40\nillum 2\n"
                "map_Ka textures/checker.png\nmap_Kd textures/checker.png\n")
        f.write("\nnewmtl globe\nKa 0.3 0.3 0.3\nKd 1 1 1\nKs 0.6 0.6 0.6\nNs 80\nillum 2\n"
                "map_Kd textures/globe.png\nmap_Ks textures/globe_spec.png\n")
        f.write("\nnewmtl crate\nKa 0.2 0.2 0.2\nKd 1 1 1\nKs 0.2 0.2 0.2\nNs 16\nillum 2\n"
                "map_Kd textures/crate.png\nmap_Ns -s 2 2 textures/crate_ns.png\n")
        f.write("\nnewmtl fence\nKa 0.3 0.3 0.3\nKd 0.75 0.7 0.6\nKs 0.1 0.1 0.1\nNs 10\nillum 2\n"
                "map_Kd textures/crate.png\nmap_d textures/fence_d.png\n")
    os.makedirs(os.path.join(OUT, "textures"), exist_ok=True)
    write_png("textures/checker.png", 256, 256,
              lambda x, y: (235, 235, 225) if ((x // 32) + (y // 32)) % 2 == 0 else (40, 45, 60))

    def globe_px(x, y):  # 256 × 128: latitude bands, meridians every 30°, a red prime meridian
        lat = (y + 0.5) / 128
        band = int(lat * 6) % 2
        base = (40, 90, 170) if band else (60, 140, 90)
        if x % (256 // 12) == 0 or y % (128 // 6) == 0:
            base = (230, 230, 210)
        if x < 3:
            base = (220, 40, 30)
        return base

    write_png("textures/globe.png", 256, 128, globe_px)
    write_png("textures/globe_spec.png", 64, 32, lambda x, y: (255,) * 3 if (y // 8) % 2 else (30,) * 3)

    def crate_px(x, y):  # 128 × 128: planks with a frame
        edge = x < 10 or y < 10 or x >= 118 or y >= 118 or abs(x - y) < 7
        grain = 20 * math.sin(y * 0.45 + 3 * math.sin(x * 0.07))
        if edge:
            return (110, 70, 35)
        return tuple(max(0, min(255, int(c + grain))) for c in (185, 135, 80))

    write_png("textures/crate.png", 128, 128, crate_px)
    # The fence's cut-out: slats (white, kept) with gaps (black, cut), and a rail across.
    write_png("textures/fence_d.png", 64, 64,
              lambda x, y: (255,) * 3 if (x % 32 < 22 or 20 <= y < 30) and y >= 4 else (0,) * 3)
    write_png("textures/crate_ns.png", 32, 32, lambda x, y: (255,) * 3 if (x + y) % 8 < 4 else (64,) * 3)


def normal_map_from_height(height, width, rows, strength):
    """A tangent-space normal map (docs/textures.md: n = 2c − 1, x along +u, y along +v, i.e. up
    the image) of the height field height(x, y) (texel units, row 0 at the top, repeating), by
    central differences scaled by `strength`."""
    def px(x, y):
        dhdx = (height((x + 1) % width, y) - height((x - 1) % width, y)) * 0.5
        dhdv = (height(x, (y - 1) % rows) - height(x, (y + 1) % rows)) * 0.5  # +v is up
        n = (-strength * dhdx, -strength * dhdv, 1.0)
        length = math.sqrt(sum(c * c for c in n))
        return tuple(int(round(255 * (0.5 + 0.5 * c / length))) for c in n)
    return px


def bumped():
    """Issue 14's normal and bump maps: a tiled floor whose grout bevels come from a normal map
    (norm), a crate whose planks and nail heads come from a height map (bump -bm), and a sphere
    with a normal map of ridges following its UVs, under a raking light."""
    half = 6.0
    floor_v = [(-half, 0, -half), (half, 0, -half), (half, 0, half), (-half, 0, half)]
    floor_uv = [(x / 2.0, -z / 2.0) for x, _, z in floor_v]  # one texture (2 × 2 tiles) per 2 units
    floor = ("floor", "tiles", floor_v, [(0, 1, 0)] * 4, floor_uv, [(0, 3, 2, 1)])
    # The crate: as textured()'s, each face the whole texture.
    bx, by, bz, h = 0.9, 0.6, 0.3, 0.6
    cv, cn, ct, cf = [], [], [], []
    axes = [((1, 0, 0), (0, 0, -1), (0, 1, 0)), ((-1, 0, 0), (0, 0, 1), (0, 1, 0)),
            ((0, 1, 0), (1, 0, 0), (0, 0, -1)), ((0, -1, 0), (1, 0, 0), (0, 0, 1)),
            ((0, 0, 1), (1, 0, 0), (0, 1, 0)), ((0, 0, -1), (-1, 0, 0), (0, 1, 0))]
    for n, u, w in axes:
        k = len(cv)
        for su, sw in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            cv.append(tuple((bx, by, bz)[i] + h * (n[i] + su * u[i] + sw * w[i]) for i in range(3)))
            cn.append(n)
            ct.append(((su + 1) / 2, (sw + 1) / 2))
        cf.append((k, k + 1, k + 2, k + 3))
    crate = ("crate", "planks", cv, cn, ct, cf)
    # The sphere: u around, v from the south pole up (as textured()'s globe).
    stacks, slices = 32, 64
    sv, sn, st, sf = [], [], [], []
    cx, cy, cz, r = -1.1, 0.8, 0.2, 0.8
    for i in range(stacks + 1):
        th = math.pi * i / stacks
        for j in range(slices + 1):
            ph = 2 * math.pi * j / slices
            nx, ny, nz = math.sin(th) * math.cos(ph), math.cos(th), -math.sin(th) * math.sin(ph)
            sv.append((cx + r * nx, cy + r * ny, cz + r * nz))
            sn.append((nx, ny, nz))
            st.append((j / slices, 1.0 - i / stacks))
    for i in range(stacks):
        for j in range(slices):
            a = i * (slices + 1) + j
            sf.append((a, a + slices + 1, a + slices + 2, a + 1))
    ball = ("ball", "ridges", sv, sn, st, sf)
    write_textured_obj("textured_bumped.obj", "textured_bumped.mtl", [floor, crate, ball])
    with open(os.path.join(OUT, "textured_bumped.mtl"), "w") as f:
        f.write("# clshade example materials (issue 14: normal and bump maps), written by "
                "scripts/make_example_models.py\n")
        f.write("\nnewmtl tiles\nKa 1 1 1\nKd 0.75 0.72 0.68\nKs 0.35 0.35 0.35\nNs 60\nillum 2\n"
                "map_Kd textures/tiles.png\nnorm textures/tiles_normal.png\n")
        f.write("\nnewmtl planks\nKa 0.2 0.2 0.2\nKd 1 1 1\nKs 0.15 0.15 0.15\nNs 20\nillum 2\n"
                "map_Kd textures/crate.png\nbump -bm 0.012 textures/crate_height.png\n")
        f.write("\nnewmtl ridges\nKa 0.3 0.3 0.3\nKd 0.7 0.25 0.2\nKs 0.6 0.6 0.6\nNs 80\nillum 2\n"
                "norm -s 4 2 textures/ridges_normal.png\n")
    # Tiles: 2 × 2 per texture, 128 texels each way, a grout line with a bevel 6 texels wide.
    def tile_height(x, y):
        d = min(x % 64, 63 - x % 64, y % 64, 63 - y % 64)  # texels to the nearest tile edge
        return min(max((d - 1.5) / 6.0, 0.0), 1.0) * 6.0
    write_png("textures/tiles_normal.png", 128, 128, normal_map_from_height(tile_height, 128, 128, 1.0))
    write_png("textures/tiles.png", 128, 128,
              lambda x, y: (95, 90, 85) if min(x % 64, 63 - x % 64, y % 64, 63 - y % 64) < 2
              else ((210, 200, 185) if ((x // 64) + (y // 64)) % 2 == 0 else (170, 120, 90)))
    # The crate's height: plank grooves following crate.png's frame and diagonal, nail heads.
    def crate_height(x, y):
        edge = x < 10 or y < 10 or x >= 118 or y >= 118
        groove = abs(x - y) < 7 or (not edge and (x < 13 or y < 13 or x >= 115 or y >= 115))
        value = 0.15 if groove else (1.0 if edge else 0.75 + 0.08 * math.sin(y * 0.45 + 3 * math.sin(x * 0.07)))
        for nx, ny in ((5, 5), (122, 5), (5, 122), (122, 122)):
            if (x - nx) ** 2 + (y - ny) ** 2 <= 9:
                value = 1.0 + 0.3 * (1 - ((x - nx) ** 2 + (y - ny) ** 2) / 9.0)
        return value
    write_png("textures/crate_height.png", 128, 128,
              lambda x, y: (int(round(min(crate_height(x, y), 1.3) / 1.3 * 255)),) * 3)
    # Ridges: a sine in u, 16 texels a period, on a 64 × 32 map.
    write_png("textures/ridges_normal.png", 64, 32,
              normal_map_from_height(lambda x, y: 2.5 * math.sin(2 * math.pi * x / 16), 64, 32, 1.0))


if __name__ == "__main__":
    os.makedirs(OUT, exist_ok=True)
    lecture_spheres()
    showroom()
    textured()
    bumped()
    area_room()
