#!/usr/bin/env python3
"""Writes a big valid OBJ for the limits' long runs (docs/limits.md): an n x n grid of vertices
(a gently curved sheet, z = 0.1 sin(x) cos(y)) and 2 (n-1)^2 triangles, streamed row by row so the
generator itself holds one row. n = 5000 gives 25 M vertices, 50 M triangles, about 2 GB.

    python3 scripts/make_big_obj.py OUT.obj [n]
"""
import math
import sys


def main():
    out = sys.argv[1]
    n = int(sys.argv[2]) if len(sys.argv) > 2 else 5000
    with open(out, "w", buffering=1 << 24) as f:
        f.write("# %d x %d grid: %d vertices, %d triangles\n" % (n, n, n * n, 2 * (n - 1) ** 2))
        step = 10.0 / (n - 1)
        for j in range(n):
            y = -5.0 + j * step
            cy = 0.1 * math.cos(y)
            f.write("".join("v %.5f %.5f %.5f\n" % (-5.0 + i * step, y, cy * math.sin(-5.0 + i * step))
                            for i in range(n)))
        for j in range(n - 1):
            rows = []
            base = j * n + 1
            for i in range(n - 1):
                a = base + i
                b = a + 1
                c = a + n
                d = c + 1
                rows.append("f %d %d %d\nf %d %d %d\n" % (a, b, d, a, d, c))
            f.write("".join(rows))


if __name__ == "__main__":
    main()
