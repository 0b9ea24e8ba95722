#!/usr/bin/env python3
"""Writes the many-light examples (issue 11, SPEC §3.7): a night city of street blocks, each block
a tile of 20 x 20 m with a building in the middle, 16 street lamps around it (point lights, their
heads small emissive spheres) and 4 wall lamps on its facades (spot lights pointing down at the
street), 20 lights a tile. 1,000 / 10,000 / 100,000 lights are 2 / 20 / 200 blocks of 5 x 5 tiles.

    python3 scripts/make_many_lights.py            # writes examples/many_lights_{1k,10k,100k}.json
                                                   # and examples/models/city_block.obj, city.mtl

The lights carry no "range": the scene's "light_cutoff" gives every one the range
sqrt(max(I) / E) (10 m for a street lamp), so the files stay small. The geometry is two small
OBJ file of 5 x 5 tiles (examples/models/city_block.obj) instanced by the scene's meshes, each
block turned by a multiple of 90 degrees.
Deterministic: the same files every run.
"""
import math
import os
import random

ROOT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..")
EXAMPLES = os.path.join(ROOT, "examples")
MODELS = os.path.join(EXAMPLES, "models")
TILE = 20.0  # metres
LAMP_HEIGHT = 4.0
WALL_LAMP_HEIGHT = 5.0
BUILDING_HALF = 6.0
CUTOFF = 0.06  # E: range = sqrt(max(I) / E)
BLOCK = 5  # tiles a side of the block model


def lamp_ring():
    """The 16 street lamp positions (x, z) of a tile, 2 m out from the building."""
    pts = []
    for i in range(4):
        for s in (-8.0, -4.0, 0.0, 4.0):
            pts.append([(s, -8.0), (8.0, s), (-s, 8.0), (-8.0, -s)][i])
    return pts


def wall_lamps():
    """(position, direction) of the 4 facade spot lights: mid-facade, pointing out and down."""
    h, y = BUILDING_HALF + 0.3, WALL_LAMP_HEIGHT
    return [((0.0, y, -h), (0.0, -1.0, -0.8)), ((h, y, 0.0), (0.8, -1.0, 0.0)),
            ((0.0, y, h), (0.0, -1.0, 0.8)), ((-h, y, 0.0), (-0.8, -1.0, 0.0))]


class Obj:
    def __init__(self):
        self.v, self.vn, self.faces = [], [], []  # faces: (material, [(v, vn)...])

    def vertex(self, p, n):
        self.v.append(p)
        self.vn.append(n)
        return len(self.v)

    def octahedron(self, c, r, material):
        dirs = [(1, 0, 0), (-1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1), (0, 0, -1)]
        idx = [self.vertex(tuple(c[k] + r * d[k] for k in range(3)), d) for d in dirs]
        px, nx, py, ny, pz, nz = idx
        for a, b, t in [(px, py, pz), (pz, py, nx), (nx, py, nz), (nz, py, px),
                        (pz, ny, px), (nx, ny, pz), (nz, ny, nx), (px, ny, nz)]:
            self.faces.append((material, [a, b, t]))

    def post(self, x, z, half, height, material):
        """An open square prism from the ground to `height` (4 quads as 8 triangles)."""
        corners = [(x - half, z - half), (x + half, z - half), (x + half, z + half),
                   (x - half, z + half)]
        normals = [(0, 0, -1), (1, 0, 0), (0, 0, 1), (-1, 0, 0)]
        for i in range(4):
            (x0, z0), (x1, z1), n = corners[i], corners[(i + 1) % 4], normals[i]
            a = self.vertex((x0, 0.0, z0), n)
            b = self.vertex((x1, 0.0, z1), n)
            c = self.vertex((x1, height, z1), n)
            d = self.vertex((x0, height, z0), n)
            self.faces.append((material, [a, c, b]))
            self.faces.append((material, [a, d, c]))

    def quad(self, p, n, material):
        idx = [self.vertex(q, n) for q in p]
        self.faces.append((material, [idx[0], idx[1], idx[2]]))
        self.faces.append((material, [idx[0], idx[2], idx[3]]))

    def write(self, path, mtl):
        def num(x):
            s = f"{x:.4f}".rstrip("0").rstrip(".")
            return "0" if s in ("-0", "") else s

        with open(path, "w") as f:
            f.write(f"# written by scripts/make_many_lights.py\nmtllib {mtl}\n")
            for p in self.v:
                f.write("v " + " ".join(num(c) for c in p) + "\n")
            for n in self.vn:
                f.write("vn " + " ".join(num(c) for c in n) + "\n")
            current = None
            for material, idx in self.faces:
                if material != current:
                    f.write(f"usemtl {material}\n")
                    current = material
                f.write("f " + " ".join(f"{i}//{i}" for i in idx) + "\n")


def tile_offsets():
    """Centres (x, z) of the BLOCK x BLOCK tiles of a block, the block centred on the origin."""
    return [((i + 0.5) * TILE - BLOCK * TILE / 2, (k + 0.5) * TILE - BLOCK * TILE / 2)
            for i in range(BLOCK) for k in range(BLOCK)]


def write_models():
    rng = random.Random(11)
    block = Obj()
    h, b = TILE / 2, BUILDING_HALF
    for cx, cz in tile_offsets():
        block.quad([(cx - h, 0, cz - h), (cx - h, 0, cz + h), (cx + h, 0, cz + h),
                    (cx + h, 0, cz - h)], (0, 1, 0), "street")
        for x, z in lamp_ring():
            block.post(cx + x, cz + z, 0.06, LAMP_HEIGHT - 0.2, "pole")
            block.octahedron((cx + x, LAMP_HEIGHT, cz + z), 0.22, "lamp")
        for (x, y, z), _ in wall_lamps():
            block.octahedron((cx + x, y, cz + z), 0.15, "wall_lamp")
        y = 3 + 9 * rng.random() ** 2  # the building's height
        block.quad([(cx - b, y, cz - b), (cx - b, y, cz + b), (cx + b, y, cz + b),
                    (cx + b, y, cz - b)], (0, 1, 0), "roof")
        for n, quad in [((0, 0, -1), [(-b, 0, -b), (-b, 1, -b), (b, 1, -b), (b, 0, -b)]),
                        ((1, 0, 0), [(b, 0, -b), (b, 1, -b), (b, 1, b), (b, 0, b)]),
                        ((0, 0, 1), [(b, 0, b), (b, 1, b), (-b, 1, b), (-b, 0, b)]),
                        ((-1, 0, 0), [(-b, 0, b), (-b, 1, b), (-b, 1, -b), (-b, 0, -b)])]:
            block.quad([(cx + px, py * y, cz + pz) for px, py, pz in quad], n, "wall")
    block.write(os.path.join(MODELS, "city_block.obj"), "city.mtl")

    with open(os.path.join(MODELS, "city.mtl"), "w") as f:
        f.write("# written by scripts/make_many_lights.py\n"
                "newmtl street\nKd 0.30 0.30 0.32\nKs 0.15 0.15 0.15\nNs 30\nillum 2\n"
                "newmtl pole\nKd 0.20 0.20 0.22\nKs 0.4 0.4 0.4\nNs 60\nillum 2\n"
                "newmtl lamp\nKd 0 0 0\nKe 4.0 3.0 1.6\nillum 2\n"
                "newmtl wall_lamp\nKd 0 0 0\nKe 2.5 2.8 3.5\nillum 2\n"
                "newmtl roof\nKd 0.25 0.22 0.20\nillum 2\n"
                "newmtl wall\nKd 0.55 0.50 0.45\nKs 0.05 0.05 0.05\nNs 10\nillum 2\n")


def num(x, digits=2):
    s = f"{x:.{digits}f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


def vec(v, digits=2):
    return "[" + ",".join(num(c, digits) for c in v) + "]"


def write_scene(name, nx, nz, seed):
    """nx x nz blocks, each turned by a multiple of 90 degrees; their lights turned with them."""
    rng = random.Random(seed)
    width, depth = nx * BLOCK * TILE, nz * BLOCK * TILE
    meshes, lights = [], []
    for i in range(nx):
        for k in range(nz):
            bx = (i + 0.5) * BLOCK * TILE - width / 2
            bz = (k + 0.5) * BLOCK * TILE - depth / 2
            turn = rng.randrange(4)
            meshes.append('{"obj":"models/city_block.obj","translate":%s,"rotate_deg":[0,%d,0]}'
                          % (vec((bx, 0, bz)), 90 * turn))
            c, s = round(math.cos(turn * math.pi / 2)), round(math.sin(turn * math.pi / 2))

            def place(x, y, z):  # rotate about +Y by turn·90°, then translate
                return (bx + c * x + s * z, y, bz - s * x + c * z)

            for cx, cz in tile_offsets():
                for x, z in lamp_ring():  # warm sodium-ish street lamps, a little uneven
                    f = 0.7 + 0.5 * rng.random()
                    lights.append('{"type":"point","position":%s,"intensity":%s}' %
                                  (vec(place(cx + x, LAMP_HEIGHT, cz + z)),
                                   vec((6 * f, 4.5 * f, 2.5 * f), 2)))
                for (x, y, z), (dx, dy, dz) in wall_lamps():  # cool facade spots
                    f = 0.7 + 0.5 * rng.random()
                    d = place(dx, dy, dz)
                    lights.append('{"type":"spot","position":%s,"direction":%s,"intensity":%s}' %
                                  (vec(place(cx + x, y, cz + z)),
                                   vec((d[0] - bx, dy, d[2] - bz)),
                                   vec((8 * f, 9 * f, 10.5 * f), 2)))
    # An elevated view over the city from one corner, the whole grid in frame.
    extent = max(width, depth)
    eye = (-0.55 * width, 0.35 * extent + 25, 0.6 * depth)
    look = (0.05 * width, 0, -0.05 * depth)
    camera = ('{"position":%s,"look_at":%s,"up":[0,1,0],"fov_y_deg":40,'
              '"width":1920,"height":1080}' % (vec(eye), vec(look)))
    with open(os.path.join(EXAMPLES, name), "w") as f:
        f.write('{\n"camera":%s,\n"ambient":[0.01,0.01,0.015],\n"background":[0.01,0.012,0.03],\n'
                '"light_cutoff":%s,\n' % (camera, num(CUTOFF)))
        f.write('"meshes":[\n' + ",\n".join(meshes) + "\n],\n")
        f.write('"lights":[\n' + ",\n".join(lights) + "\n]\n}\n")
    return len(lights)


def main():
    write_models()
    for name, nx, nz in [("many_lights_1k.json", 2, 1), ("many_lights_10k.json", 5, 4),
                         ("many_lights_100k.json", 20, 10)]:
        n = write_scene(name, nx, nz, seed=nx * 1000 + nz)
        print(f"examples/{name}: {n} lights, {nx * nz} blocks of {BLOCK} x {BLOCK} tiles")


if __name__ == "__main__":
    main()
