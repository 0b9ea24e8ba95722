#!/usr/bin/env python3
"""Fits the exp2 polynomial of kernels/brdf.h's spec_pow: p(f) = 1 + c1·f + c2·f² + c3·f³ + c4·f⁴
≈ 2^f on [−½, ½], for the least maximum relative error, with p(0) = 1 exactly (so x^n is exact
where n·log2(x) is an integer, 1^n = 1 among them).

Method: weighted least squares on Chebyshev nodes, the weights raised where the error is largest
(Lawson's iteration), which converges to the minimax fit. Pure Python, no packages.

    python3 scripts/fit_exp2.py          # prints the coefficients and the maximum relative error,
                                         # in double and as float32 Horner evaluation does it
"""
import math
import struct


def f32(x):
    return struct.unpack("f", struct.pack("f", x))[0]


def solve(a, b):
    """Gaussian elimination with partial pivoting: a·x = b (a small, dense)."""
    n = len(b)
    m = [row[:] + [b[i]] for i, row in enumerate(a)]
    for c in range(n):
        p = max(range(c, n), key=lambda r: abs(m[r][c]))
        m[c], m[p] = m[p], m[c]
        for r in range(c + 1, n):
            k = m[r][c] / m[c][c]
            for j in range(c, n + 1):
                m[r][j] -= k * m[c][j]
    x = [0.0] * n
    for r in reversed(range(n)):
        x[r] = (m[r][n] - sum(m[r][j] * x[j] for j in range(r + 1, n))) / m[r][r]
    return x


def fit(degree=4, nodes=2001, iterations=400):
    fs = [0.5 * math.cos(math.pi * i / (nodes - 1)) for i in range(nodes)]
    w = [1.0] * nodes
    for _ in range(iterations):
        # minimise Σ w·((p(f) − 2^f)/2^f)², p(f) = 1 + Σ c_k f^k: linear in c
        rows = [[f**k / 2.0**f for k in range(1, degree + 1)] for f in fs]
        rhs = [(2.0**f - 1.0) / 2.0**f for f in fs]
        ata = [[sum(w[i] * rows[i][a] * rows[i][b] for i in range(nodes)) for b in range(degree)]
               for a in range(degree)]
        atb = [sum(w[i] * rows[i][a] * rhs[i] for i in range(nodes)) for a in range(degree)]
        c = solve(ata, atb)
        err = [abs(1.0 + sum(c[k - 1] * f**k for k in range(1, degree + 1)) - 2.0**f) / 2.0**f
               for f in fs]
        top = max(err)
        w = [wi * (e / top + 1e-3) ** 0.3 for wi, e in zip(w, err)]
        s = max(w)
        w = [wi / s for wi in w]
    return c, top


def float_error(c, samples=200001):
    cf = [f32(x) for x in c]
    worst = 0.0
    for i in range(samples):
        f = f32(-0.5 + i / (samples - 1))
        q = 0.0
        for k in reversed(cf):
            q = f32(f32(q * f) + k) if q else k
        p = f32(1.0 + f32(f * q))
        worst = max(worst, abs(p - 2.0**f) / 2.0**f)
    return worst


if __name__ == "__main__":
    c, top = fit()
    print("coefficients c1..c4:", ", ".join("%.9g" % x for x in c))
    print("max relative error: %.3g (double), %.3g (float32 Horner)" % (top, float_error(c)))
