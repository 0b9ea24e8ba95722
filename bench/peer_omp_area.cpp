// clshade-bench — the area-light peer (see peer_omp_area.h). Written for the bench from SPEC §3.4
// and docs/area_lights.md: the polygon is clipped to each horizon as its edges stream past (an
// edge above adds its term, one crossing adds its part above and remembers where it left or came
// back, the horizon segment closes the clipped polygon), Lambert's edge term θ·γ_z for the
// clamped cosine, Van Oosterom & Strackee's triangle (ẑ, a, b) for the solid angle. The edge
// angles are atan2f (vectorised by glibc's libmvec under -ffast-math: the C name from <math.h>,
// as bench/peer_omp.cpp explains for expf) or, with poly_atan, Cephes' atanf polynomial after a
// one-division octant reduction.
#include "bench/peer_omp_area.h"

#include <math.h>

#include <algorithm>
#include <cstdint>

#include <omp.h>
#include <xmmintrin.h>

#include "kernels/clshade_types.h"
#include "kernels/ltc_table.h"

namespace clshade::bench {

namespace {

constexpr int kBlock = 256;  // pixels a block: the per-pixel state below stays in L1

struct Block {
    const float *Px, *Py, *Pz, *Nx, *Ny, *Nz;
    // the LTC frame (x, y; z = N) and the table entry of every pixel, made once a block
    float Tx[kBlock], Ty[kBlock], Tz[kBlock], Bx[kBlock], By[kBlock], Bz[kBlock];
    float a[kBlock], b[kBlock], c[kBlock], d[kBlock], norm[kBlock], w[kBlock], k[kBlock];
    float dr[kBlock], dg[kBlock], db[kBlock];  // Σ L_e · ∫ max(0, N·ω) dω
    float sr[kBlock], sg[kBlock], sb[kBlock];  // Σ L_e · ∫ S dω (LTC)
};

#define PEER_INLINE inline __attribute__((always_inline))

// atan2(y, x) over (−π, π]. Cephes atanf on |t| ≤ tan(π/8): t = min/max of |x|, |y|, or, past
// tan(π/8), (min − max)/(min + max) with π/4 added back (one division either way).
PEER_INLINE float poly_atan2(float y, float x) {
    const float ax = fabsf(x), ay = fabsf(y);
    const float mx = fmaxf(ax, ay), mn = fminf(ax, ay);
    const bool high = mn > 0.41421356f * mx;
    const float t = (high ? mn - mx : mn) / fmaxf(high ? mn + mx : mx, 1e-30f);
    const float z = t * t;
    float r = (((8.05374449538e-2f * z - 1.38776856032e-1f) * z + 1.99777106478e-1f) * z -
               3.33329491539e-1f) *
                  z * t +
              t;
    r = high ? r + 0.78539816f : r;
    r = ay > ax ? 1.57079633f - r : r;
    r = x < 0.0f ? 3.14159265f - r : r;
    return y < 0.0f ? -r : r;
}

template <bool kPoly>
PEER_INLINE float angle(float y, float x) {
    return kPoly ? poly_atan2(y, x) : atan2f(y, x);
}

// Lambert's edge term for the edge a → b seen from the origin: θ · (b × a)_z / |b × a|,
// θ = atan2(|b × a|, a·b).
template <bool kPoly>
PEER_INLINE float cosine_edge(float ax, float ay, float az, float bx, float by, float bz) {
    const float gx = by * az - bz * ay, gy = bz * ax - bx * az, gz = bx * ay - by * ax;
    const float s2 = fmaxf(gx * gx + gy * gy + gz * gz, 1e-36f);
    const float inv = 1.0f / sqrtf(s2);
    return angle<kPoly>(s2 * inv, ax * bx + ay * by + az * bz) * gz * inv;
}

// The signed solid angle of the spherical triangle (ẑ, a, b): 2·atan2((b × a)_z,
// |a||b| + a_z|b| + b_z|a| + a·b).
template <bool kPoly>
PEER_INLINE float solid_edge(float ax, float ay, float az, float bx, float by, float bz) {
    const float gz = bx * ay - by * ax;
    const float la = sqrtf(ax * ax + ay * ay + az * az), lb = sqrtf(bx * bx + by * by + bz * bz);
    return 2.0f * angle<kPoly>(gz, la * lb + az * lb + bz * la + ax * bx + ay * by + az * bz);
}

// One streamed clip of a polygon to z > 0, the edge a → b: the edge sums so far (sum: the
// clamped cosine's, solid: the solid angle's), where it left (e) and came back (f), whether it
// left. Every term is computed and then selected (no call under a condition: GCC if-converts
// only straight-line code), and the state is scalars (a struct local in an `omp simd` loop is
// privatised as an array of structs, which GCC 12 does not vectorise).
// The edge's part above the horizon goes out as (ox0, oy0, oz0) → (ox1, oy1, oz1); where it
// has none, both are the same point (an empty edge: no term, no crossing).
template <bool kPoly, bool kSolid>
PEER_INLINE void clip_edge(float& sum, float& solid, float& ex, float& ey, float& ez, float& fx,
                           float& fy, float& fz, float& crossed, float ax, float ay, float az,
                           float bx, float by, float bz, float& ox0, float& oy0, float& oz0,
                           float& ox1, float& oy1, float& oz1) {
    const bool ina = az > 0.0f, inb = bz > 0.0f;
    const float t = az / (ina != inb ? az - bz : 1.0f);
    const float hx = ax + t * (bx - ax), hy = ay + t * (by - ay), hz = az + t * (bz - az);
    const float x0 = ina ? ax : hx, y0 = ina ? ay : hy, z0 = ina ? az : hz;
    const float x1 = inb ? bx : hx, y1 = inb ? by : hy, z1 = inb ? bz : hz;
    const bool any = fmaxf(az, bz) > 0.0f;
    ox0 = x0, oy0 = y0, oz0 = z0, ox1 = x1, oy1 = y1, oz1 = z1;
    const float e = cosine_edge<kPoly>(x0, y0, z0, x1, y1, z1);
    sum += any ? e : 0.0f;
    if (kSolid) {
        const float o = solid_edge<kPoly>(x0, y0, z0, x1, y1, z1);
        solid += any ? o : 0.0f;
    }
    const float leaves = (ina ? 1.0f : 0.0f) * (inb ? 0.0f : 1.0f);
    const float enters = (inb ? 1.0f : 0.0f) * (ina ? 0.0f : 1.0f);
    ex = leaves != 0.0f ? hx : ex, ey = leaves != 0.0f ? hy : ey, ez = leaves != 0.0f ? hz : ez;
    fx = enters != 0.0f ? hx : fx, fy = enters != 0.0f ? hy : fy, fz = enters != 0.0f ? hz : fz;
    crossed = fmaxf(crossed, leaves);
}

// A point through M⁻¹ = [[a, 0, b], [0, c, 0], [d, 0, 1]]. Outputs by reference, as
// clip_edge's (a lambda capturing the loop's locals, or a select on a mask made from a float,
// kept GCC 12 from vectorising the loop: 6.6× slower).
PEER_INLINE void ltc_point(float a, float b, float c, float d, float x, float y, float z, float& sx,
                           float& sy, float& sz) {
    sx = a * x + b * z, sy = c * y, sz = d * x + z;
}

// Pixels [0, n) of a block under one light of N vertices.
template <int N, bool kPoly>
void light_block(Block& bk, int n, const PeerAreaLight& L) {
    const float* __restrict Px = bk.Px, * __restrict Py = bk.Py, * __restrict Pz = bk.Pz;
    const float* __restrict Nx = bk.Nx, * __restrict Ny = bk.Ny, * __restrict Nz = bk.Nz;
    const float* __restrict Tx = bk.Tx, * __restrict Ty = bk.Ty, * __restrict Tz = bk.Tz;
    const float* __restrict Bx = bk.Bx, * __restrict By = bk.By, * __restrict Bz = bk.Bz;
    const float* __restrict A = bk.a, * __restrict Bm = bk.b, * __restrict C = bk.c;
    const float* __restrict Dm = bk.d;
    const float* __restrict Norm = bk.norm, * __restrict W = bk.w, * __restrict K = bk.k;
    float* __restrict dr = bk.dr, * __restrict dg = bk.dg, * __restrict db = bk.db;
    float* __restrict sr = bk.sr, * __restrict sg = bk.sg, * __restrict sb = bk.sb;
    const float* __restrict vx = L.vx, * __restrict vy = L.vy, * __restrict vz = L.vz;
    const float lnx = L.nx, lny = L.ny, lnz = L.nz, off = L.offset;
    const float Lr = L.r, Lg = L.g, Lb = L.b;
    const float two_sided = L.two_sided ? 1.0f : 0.0f;
#pragma omp simd
    for (int i = 0; i < n; ++i) {
        const float side = lnx * Px[i] + lny * Py[i] + lnz * Pz[i] - off;
        // masks as floats: GCC 12 does not vectorise a || of two comparisons (it becomes a
        // select of one mask width into another)
        const float orient = side > 0.0f ? 1.0f : -1.0f;
        const float seen = fmaxf(side > 0.0f ? 1.0f : 0.0f, two_sided * side < 0.0f ? 1.0f : 0.0f);
        const float a = A[i], b = Bm[i], c = C[i], dd = Dm[i];
        float d_sum = 0, d_unused = 0, d_ex = 0, d_ey = 0, d_ez = 0, d_fx = 0, d_fy = 0, d_fz = 0,
              d_crossed = 0;
        float s_sum = 0, s_solid = 0, s_ex = 0, s_ey = 0, s_ez = 0, s_fx = 0, s_fy = 0, s_fz = 0,
              s_crossed = 0;
        float lx0 = 0, ly0 = 0, lz0 = 0;
#pragma GCC unroll 17
        for (int k = 0; k <= N; ++k) {
            const int v = k < N ? k : 0;
            const float dx = vx[v] - Px[i], dy = vy[v] - Py[i], dz = vz[v] - Pz[i];
            const float lx = Tx[i] * dx + Ty[i] * dy + Tz[i] * dz;
            const float ly = Bx[i] * dx + By[i] * dy + Bz[i] * dz;
            const float lz = Nx[i] * dx + Ny[i] * dy + Nz[i] * dz;
            if (k > 0) {
                // clipped to N's horizon; its part above, through M⁻¹, clipped again to the
                // distribution's own horizon
                float x0, y0, z0, x1, y1, z1;
                clip_edge<kPoly, false>(d_sum, d_unused, d_ex, d_ey, d_ez, d_fx, d_fy, d_fz,
                                        d_crossed, lx0, ly0, lz0, lx, ly, lz, x0, y0, z0, x1, y1,
                                        z1);
                float ax, ay, az, bx, by, bz;
                ltc_point(a, b, c, dd, x0, y0, z0, ax, ay, az);
                ltc_point(a, b, c, dd, x1, y1, z1, bx, by, bz);
                clip_edge<kPoly, true>(s_sum, s_solid, s_ex, s_ey, s_ez, s_fx, s_fy, s_fz,
                                       s_crossed, ax, ay, az, bx, by, bz, x0, y0, z0, x1, y1, z1);
            }
            lx0 = lx, ly0 = ly, lz0 = lz;
        }
        {  // the first clip's horizon segment, exit → entry, closes its polygon (where it did
           // not cross, both ends are the origin: an empty edge)
            float ax, ay, az, bx, by, bz;
            ltc_point(a, b, c, dd, d_ex * d_crossed, d_ey * d_crossed, d_ez * d_crossed, ax, ay,
                      az);
            ltc_point(a, b, c, dd, d_fx * d_crossed, d_fy * d_crossed, d_fz * d_crossed, bx, by,
                      bz);
            float x0, y0, z0, x1, y1, z1;
            clip_edge<kPoly, true>(s_sum, s_solid, s_ex, s_ey, s_ez, s_fx, s_fy, s_fz, s_crossed,
                                   ax, ay, az, bx, by, bz, x0, y0, z0, x1, y1, z1);
        }
        // the horizon segments exit → entry close the clipped polygons
        const float d_close = cosine_edge<kPoly>(d_ex, d_ey, d_ez, d_fx, d_fy, d_fz);
        const float s_close = cosine_edge<kPoly>(s_ex, s_ey, s_ez, s_fx, s_fy, s_fz);
        const float o_close = solid_edge<kPoly>(s_ex, s_ey, s_ez, s_fx, s_fy, s_fz);
        const float diffuse_sum = d_sum + (d_crossed != 0.0f ? d_close : 0.0f);
        const float cos_sum = s_sum + (s_crossed != 0.0f ? s_close : 0.0f);
        const float omega = s_solid + (s_crossed != 0.0f ? o_close : 0.0f);
        const float diffuse = seen != 0.0f ? fmaxf(0.5f * orient * diffuse_sum, 0.0f) : 0.0f;
        const float D = W[i] * (0.5f * cos_sum) * 0.31830989f + (1.0f - W[i]) * omega * 0.15915494f;
        // the LTC's integral plus N's own cosine (k · the diffuse integral)
        const float spec = seen != 0.0f ? Norm[i] * fmaxf(orient * D, 0.0f) + K[i] * diffuse : 0.0f;
        dr[i] += Lr * diffuse;
        dg[i] += Lg * diffuse;
        db[i] += Lb * diffuse;
        sr[i] += Lr * spec;
        sg[i] += Lg * spec;
        sb[i] += Lb * spec;
    }
}

template <bool kPoly>
void shade_light(Block& bk, int n, const PeerAreaLight& L) {
    switch (L.n) {
        case 3:
            return light_block<3, kPoly>(bk, n, L);
        case 4:
            return light_block<4, kPoly>(bk, n, L);
        case 5:
            return light_block<5, kPoly>(bk, n, L);
        case 6:
            return light_block<6, kPoly>(bk, n, L);
        case 7:
            return light_block<7, kPoly>(bk, n, L);
        case 8:
            return light_block<8, kPoly>(bk, n, L);
        case 9:
            return light_block<9, kPoly>(bk, n, L);
        case 10:
            return light_block<10, kPoly>(bk, n, L);
        case 11:
            return light_block<11, kPoly>(bk, n, L);
        case 12:
            return light_block<12, kPoly>(bk, n, L);
        case 13:
            return light_block<13, kPoly>(bk, n, L);
        case 14:
            return light_block<14, kPoly>(bk, n, L);
        case 15:
            return light_block<15, kPoly>(bk, n, L);
        case 16:
            return light_block<16, kPoly>(bk, n, L);
        default:
            return;
    }
}

// The block's LTC frames and table entries (bilinear in x = log2(1 + Ns) and u = sqrt(1 − N·V),
// clamped to the grid: docs/area_lights.md).
void prepare_block(Block& bk, int n, const float* Vx, const float* Vy, const float* Vz,
                   const float* Ns, const float* __restrict table) {
    const float* __restrict Nx = bk.Nx, * __restrict Ny = bk.Ny, * __restrict Nz = bk.Nz;
    const float x_scale = float(CLS_LTC_NS - 1) / log2f(1.0f + CLS_LTC_NS_MAX);
#pragma omp simd
    for (int i = 0; i < n; ++i) {
        const float nx = Nx[i], ny = Ny[i], nz = Nz[i];
        const float NoV = nx * Vx[i] + ny * Vy[i] + nz * Vz[i];
        float tx = Vx[i] - nx * NoV, ty = Vy[i] - ny * NoV, tz = Vz[i] - nz * NoV;
        const float l2 = tx * tx + ty * ty + tz * tz;
        if (!(l2 > 1e-8f)) {  // V ≈ N: a round lobe, any x ⟂ N (from N's smallest axis)
            const float ax = fabsf(nx), ay = fabsf(ny), az = fabsf(nz);
            const bool ux = ax <= ay && ax <= az, uy = !ux && ay <= az;
            const float ex = ux ? 1.0f : 0.0f, ey = uy ? 1.0f : 0.0f, ez = !ux && !uy ? 1.0f : 0.0f;
            tx = ey * nz - ez * ny, ty = ez * nx - ex * nz, tz = ex * ny - ey * nx;
        }
        const float inv = 1.0f / sqrtf(fmaxf(tx * tx + ty * ty + tz * tz, 1e-30f));
        tx *= inv, ty *= inv, tz *= inv;
        bk.Tx[i] = tx, bk.Ty[i] = ty, bk.Tz[i] = tz;
        bk.Bx[i] = ny * tz - nz * ty, bk.By[i] = nz * tx - nx * tz, bk.Bz[i] = nx * ty - ny * tx;
        const float fx =
            fminf(fmaxf(log2f(1.0f + fmaxf(Ns[i], 0.0f)) * x_scale, 0.0f), float(CLS_LTC_NS - 1));
        const float fy = fminf(fmaxf(sqrtf(fmaxf(1.0f - NoV, 0.0f)) * float(CLS_LTC_NV - 1), 0.0f),
                               float(CLS_LTC_NV - 1));
        const int i0 = std::min(int(fx), CLS_LTC_NS - 2), j0 = std::min(int(fy), CLS_LTC_NV - 2);
        const float u = fx - float(i0), v = fy - float(j0);
        const int e00 = (i0 * CLS_LTC_NV + j0) * 8, e01 = e00 + 8, e10 = e00 + CLS_LTC_NV * 8,
                  e11 = e10 + 8;
        auto lerp = [&](int k) {
            return (1.0f - u) * ((1.0f - v) * table[e00 + k] + v * table[e01 + k]) +
                   u * ((1.0f - v) * table[e10 + k] + v * table[e11 + k]);
        };
        bk.a[i] = lerp(0), bk.b[i] = lerp(1), bk.c[i] = lerp(2), bk.norm[i] = lerp(3);
        bk.w[i] = lerp(4), bk.d[i] = lerp(5), bk.k[i] = lerp(6);
        bk.dr[i] = bk.dg[i] = bk.db[i] = bk.sr[i] = bk.sg[i] = bk.sb[i] = 0.0f;
    }
}

template <bool kPoly>
void shade_all(const float* g, size_t stride, size_t count,
               const std::vector<PeerAreaLight>& lights, const float* table, float* out,
               int threads) {
    const long blocks = static_cast<long>((count + kBlock - 1) / kBlock);
#pragma omp parallel num_threads(threads)
    {
        const unsigned saved_csr = _mm_getcsr();
        _mm_setcsr(saved_csr | 0x8040);  // FTZ (bit 15) | DAZ (bit 6), as peer_omp_shade
        Block bk;
#pragma omp for schedule(static)
        for (long blk = 0; blk < blocks; ++blk) {
            const size_t first = static_cast<size_t>(blk) * kBlock;
            const int n = static_cast<int>(std::min<size_t>(kBlock, count - first));
            auto plane = [&](int p) { return g + size_t(p) * stride + first; };
            bk.Px = plane(CLS_PLANE_PX), bk.Py = plane(CLS_PLANE_PY), bk.Pz = plane(CLS_PLANE_PZ);
            bk.Nx = plane(CLS_PLANE_NX), bk.Ny = plane(CLS_PLANE_NY), bk.Nz = plane(CLS_PLANE_NZ);
            prepare_block(bk, n, plane(CLS_PLANE_VX), plane(CLS_PLANE_VY), plane(CLS_PLANE_VZ),
                          plane(CLS_PLANE_NS), table);
            for (const PeerAreaLight& L : lights) shade_light<kPoly>(bk, n, L);
            const float *Kdr = plane(CLS_PLANE_KDR), *Kdg = plane(CLS_PLANE_KDG),
                        *Kdb = plane(CLS_PLANE_KDB), *Ksr = plane(CLS_PLANE_KSR),
                        *Ksg = plane(CLS_PLANE_KSG), *Ksb = plane(CLS_PLANE_KSB),
                        *Br = plane(CLS_PLANE_BASER), *Bg = plane(CLS_PLANE_BASEG),
                        *Bb = plane(CLS_PLANE_BASEB), *unlit = plane(CLS_PLANE_UNLIT);
            float *R = out + first, *G = out + stride + first, *B = out + 2 * stride + first;
#pragma omp simd
            for (int i = 0; i < n; ++i) {
                const bool u = unlit[i] != 0.0f;
                R[i] = u ? Kdr[i] : Br[i] + Kdr[i] * bk.dr[i] + Ksr[i] * bk.sr[i];
                G[i] = u ? Kdg[i] : Bg[i] + Kdg[i] * bk.dg[i] + Ksg[i] * bk.sg[i];
                B[i] = u ? Kdb[i] : Bb[i] + Kdb[i] * bk.db[i] + Ksb[i] * bk.sb[i];
            }
        }
        _mm_setcsr(saved_csr);
    }
}

}  // namespace

void peer_omp_area_shade(const float* g, size_t stride, size_t count,
                         const std::vector<PeerAreaLight>& lights, const float* table, float* out,
                         int threads, bool poly_atan) {
    if (threads <= 0) threads = omp_get_num_procs();
    if (poly_atan)
        shade_all<true>(g, stride, count, lights, table, out, threads);
    else
        shade_all<false>(g, stride, count, lights, table, out, threads);
}

}  // namespace clshade::bench
