// clshade-bench — the peer_omp implementation (see peer_omp.h). Written the way a performance-
// minded C++ programmer would, with the same algebra the kernel uses where it is plain algebra:
// N·(vL + V) as N·vL + N·V, R·V as 2(N·vL)(N·V) − V·vL, Kd and Ks applied once per pixel after the
// light sums, lights read as loop-invariant scalars. What it does not have is the kernel's
// contract-sized pow: it calls the library's expf and logf, which -ffast-math and `omp simd` let
// GCC vectorise through glibc's libmvec (_ZGVeN16v_expf, _ZGVeN16v_logf). The C names matter:
// GCC 12 finds libmvec's SIMD clones through <math.h>'s declarations, not through std::exp or
// std::log(float), whose loops stay scalar.
#include "bench/peer_omp.h"

#include <math.h>

#include <cmath>

#include <algorithm>
#include <cstdint>
#include <cstring>

#include <omp.h>
#include <xmmintrin.h>

#include "kernels/clshade_types.h"

namespace clshade::bench {

namespace {

constexpr int kBlock = 512;  // pixels a block: 16 floats a pixel of state stays in L1

struct Block {
    const float *Px, *Py, *Pz, *Nx, *Ny, *Nz, *Vx, *Vy, *Vz, *Ns;
    float NoV[kBlock];
    float dr[kBlock], dg[kBlock], db[kBlock];  // Σ E·max(0, N·vL)
    float sr[kBlock], sg[kBlock], sb[kBlock];  // Σ E·S
};

// S for one pixel: Blinn-Phong max(0,N·H)^Ns or Phong max(0,R·V)^Ns, 0 where N·vL ≤ 0.
// x^n for x in (0, 1] as exp2(n·log2 x) with short polynomials, written for this peer from the
// same idea the kernel uses (a log2/exp2 pair sized to the 1e-3 contract): the peer_omp_fastpow
// variant, to show what the library's expf/logf cost the C++ version.
inline float poly_pow(float x, float n) {
    std::int32_t bits;
    std::memcpy(&bits, &x, 4);
    std::int32_t e = (bits - 0x3f3504f3) >> 23;  // x = 2^e·m, m in [√½, √2)
    std::int32_t mbits = bits - (e << 23);
    float m;
    std::memcpy(&m, &mbits, 4);
    float t = (m - 1.0f) / (m + 1.0f), t2 = t * t;
    float log2x = float(e) + t * (2.8853900818f + t2 * (0.9617966939f + t2 * 0.5770780164f));
    float y = fmaxf(n * log2x, -126.0f);
    float k = nearbyintf(y);
    float f = y - k;  // 2^f, |f| ≤ ½: the kernel's degree-4 fit (scripts/fit_exp2.py)
    float p =
        1.0f + f * (0.693124193f + f * (0.240240986f + f * (0.0559064301f + f * 0.00958285318f)));
    std::int32_t sbits = (std::int32_t(k) + 127) << 23;
    float scale;
    std::memcpy(&scale, &sbits, 4);
    return p * scale;
}

template <bool kPhong, bool kPolyPow>
inline float specular(float NoL, float NoV, float VoL, float HoH, float Ns) {
    float c;
    if (kPhong) {
        c = 2.0f * NoL * NoV - VoL;  // R·V, R = 2(N·vL)N − vL
    } else {
        c = (NoL + NoV) / sqrtf(fmaxf(HoH, 1e-30f));  // N·H, H = vL + V
    }
    // x^Ns as expf(Ns·logf(x)) with the argument kept off the special cases: libmvec's
    // vectorised powf hands every lane whose result underflows (most of them at Ns = 1000) or
    // whose base is 0 to the scalar powf, which ran this peer at 170 M evaluations/s.
    float S = kPolyPow ? poly_pow(fmaxf(c, 1e-30f), Ns)
                       : expf(fmaxf(Ns * logf(fmaxf(c, 1e-30f)), -87.0f));
    return NoL > 0.0f && c > 0.0f ? S : 0.0f;
}

template <bool kPhong, bool kPolyPow>
void shade_block(Block& b, int n, const PeerLights& L) {
    // Local restrict copies: through `b`, a store to b.dr[i] could change b.Px itself as far
    // as GCC knows, and the loops would not vectorise.
    const float* __restrict Px = b.Px, * __restrict Py = b.Py, * __restrict Pz = b.Pz;
    const float* __restrict Nx = b.Nx, * __restrict Ny = b.Ny, * __restrict Nz = b.Nz;
    const float* __restrict Vx = b.Vx, * __restrict Vy = b.Vy, * __restrict Vz = b.Vz;
    const float* __restrict Ns = b.Ns, * __restrict NoV = b.NoV;
    float* __restrict dr = b.dr, * __restrict dg = b.dg, * __restrict db = b.db;
    float* __restrict sr = b.sr, * __restrict sg = b.sg, * __restrict sb = b.sb;
    for (size_t l = 0; l < L.px.size(); ++l) {
        const float lx = L.px[l], ly = L.py[l], lz = L.pz[l], inv_range = L.p_inv_range[l];
        const float cr = L.pr[l], cg = L.pg[l], cb = L.pb[l];
#pragma omp simd
        for (int i = 0; i < n; ++i) {
            float x = lx - Px[i], y = ly - Py[i], z = lz - Pz[i];
            float inv_d = 1.0f / sqrtf(fmaxf(x * x + y * y + z * z, 1e-30f));
            float vx = x * inv_d, vy = y * inv_d, vz = z * inv_d;
            float NoL = Nx[i] * vx + Ny[i] * vy + Nz[i] * vz;
            float VoL = Vx[i] * vx + Vy[i] * vy + Vz[i] * vz;
            float hx = vx + Vx[i], hy = vy + Vy[i], hz = vz + Vz[i];
            float HoH = hx * hx + hy * hy + hz * hz;
            float att = inv_d * inv_d;
            if (inv_range != 0.0f) {
                float r = inv_range / inv_d, r2 = r * r;
                att *= fminf(fmaxf(1.0f - r2 * r2, 0.0f), 1.0f);
            }
            float ad = att * fmaxf(NoL, 0.0f);
            float as = att * specular<kPhong, kPolyPow>(NoL, NoV[i], VoL, HoH, Ns[i]);
            dr[i] += cr * ad;
            dg[i] += cg * ad;
            db[i] += cb * ad;
            sr[i] += cr * as;
            sg[i] += cg * as;
            sb[i] += cb * as;
        }
    }
    for (size_t l = 0; l < L.sx.size(); ++l) {
        const float lx = L.sx[l], ly = L.sy[l], lz = L.sz[l], inv_range = L.s_inv_range[l];
        const float cr = L.sr[l], cg = L.sg[l], cb = L.sb[l];
        const float Dx = L.sdx[l], Dy = L.sdy[l], Dz = L.sdz[l];
        const float cos_total = L.s_cos_total[l], inv_band = L.s_inv_band[l];
#pragma omp simd
        for (int i = 0; i < n; ++i) {
            float x = lx - Px[i], y = ly - Py[i], z = lz - Pz[i];
            float inv_d = 1.0f / sqrtf(fmaxf(x * x + y * y + z * z, 1e-30f));
            float vx = x * inv_d, vy = y * inv_d, vz = z * inv_d;
            float NoL = Nx[i] * vx + Ny[i] * vy + Nz[i] * vz;
            float VoL = Vx[i] * vx + Vy[i] * vy + Vz[i] * vz;
            float hx = vx + Vx[i], hy = vy + Vy[i], hz = vz + Vz[i];
            float HoH = hx * hx + hy * hy + hz * hz;
            float att = inv_d * inv_d;
            if (inv_range != 0.0f) {
                float r = inv_range / inv_d, r2 = r * r;
                att *= fminf(fmaxf(1.0f - r2 * r2, 0.0f), 1.0f);
            }
            float cos_theta = -(vx * Dx + vy * Dy + vz * Dz);
            float delta = fminf(fmaxf((cos_theta - cos_total) * inv_band, 0.0f), 1.0f);
            float d2 = delta * delta;
            att *= d2 * d2;
            float ad = att * fmaxf(NoL, 0.0f);
            float as = att * specular<kPhong, kPolyPow>(NoL, NoV[i], VoL, HoH, Ns[i]);
            dr[i] += cr * ad;
            dg[i] += cg * ad;
            db[i] += cb * ad;
            sr[i] += cr * as;
            sg[i] += cg * as;
            sb[i] += cb * as;
        }
    }
    for (size_t l = 0; l < L.dx.size(); ++l) {
        const float x = L.dx[l], y = L.dy[l], z = L.dz[l];
        const float cr = L.dr[l], cg = L.dg[l], cb = L.db[l];
#pragma omp simd
        for (int i = 0; i < n; ++i) {
            float NoL = Nx[i] * x + Ny[i] * y + Nz[i] * z;
            float VoL = Vx[i] * x + Vy[i] * y + Vz[i] * z;
            float hx = x + Vx[i], hy = y + Vy[i], hz = z + Vz[i];
            float HoH = hx * hx + hy * hy + hz * hz;
            float ad = fmaxf(NoL, 0.0f);
            float as = specular<kPhong, kPolyPow>(NoL, NoV[i], VoL, HoH, Ns[i]);
            dr[i] += cr * ad;
            dg[i] += cg * ad;
            db[i] += cb * ad;
            sr[i] += cr * as;
            sg[i] += cg * as;
            sb[i] += cb * as;
        }
    }
}

constexpr std::uint32_t kMiss = 0xFFFFFFFFu, kNoNormal = 0xFFFFFFFFu;

// One chunk's resolved points (the frame peer's block: planes as arrays of kBlock).
struct FrameBlock {
    float Px[kBlock], Py[kBlock], Pz[kBlock], Nx[kBlock], Ny[kBlock], Nz[kBlock];
    float Vx[kBlock], Vy[kBlock], Vz[kBlock], Ns[kBlock];
    std::uint32_t pixel[kBlock], material[kBlock];
};

// SPEC §3.1 for pixel `pixel` on triangle `t`, in double.
inline void resolve_point(const PeerFrameScene& s, std::uint32_t pixel, std::uint32_t t,
                          FrameBlock& fb, int i) {
    const double px = double(pixel % std::uint32_t(s.width)) + 0.5;
    const double py = double(pixel / std::uint32_t(s.width)) + 0.5;
    const double sx = (px / s.width * 2.0 - 1.0) * s.tan_half_x;
    const double sy = (1.0 - py / s.height * 2.0) * s.tan_half_y;
    double d[3];
    for (int c = 0; c < 3; ++c) d[c] = s.forward[c] + sx * s.right[c] + sy * s.up[c];
    const double inv_len = 1.0 / std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    for (double& c : d) c *= inv_len;
    const std::uint32_t* tri = &s.tris[size_t(t) * 7];
    const double* p0 = &s.positions[size_t(tri[0]) * 3];
    const double* p1 = &s.positions[size_t(tri[1]) * 3];
    const double* p2 = &s.positions[size_t(tri[2]) * 3];
    double e1[3], e2[3], tv[3];
    for (int c = 0; c < 3; ++c) {
        e1[c] = p1[c] - p0[c];
        e2[c] = p2[c] - p0[c];
        tv[c] = s.eye[c] - p0[c];
    }
    auto cross = [](const double* a, const double* b, double* r) {
        r[0] = a[1] * b[2] - a[2] * b[1];
        r[1] = a[2] * b[0] - a[0] * b[2];
        r[2] = a[0] * b[1] - a[1] * b[0];
    };
    auto dot = [](const double* a, const double* b) {
        return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    };
    double pv[3], qv[3], ng[3];
    cross(d, e2, pv);
    cross(tv, e1, qv);
    cross(e1, e2, ng);
    const double det = dot(e1, pv), inv_det = 1.0 / det;
    double b1 = dot(tv, pv) * inv_det, b2 = dot(d, qv) * inv_det;
    const double tt = dot(e2, qv) * inv_det;
    if (!(std::fabs(det) > 1e-6 * std::sqrt(dot(ng, ng))) || !(tt > 0.0) || !std::isfinite(b1) ||
        !std::isfinite(b2))
        b1 = b2 = 1.0 / 3.0;
    const double b0 = 1.0 - b1 - b2;
    double P[3], N[3], V[3];
    for (int c = 0; c < 3; ++c) P[c] = b0 * p0[c] + b1 * p1[c] + b2 * p2[c];
    if (tri[3] == kNoNormal) {
        for (int c = 0; c < 3; ++c) N[c] = ng[c];
    } else {
        const double *n0 = &s.normals[size_t(tri[3]) * 3], *n1 = &s.normals[size_t(tri[4]) * 3],
                     *n2 = &s.normals[size_t(tri[5]) * 3];
        for (int c = 0; c < 3; ++c) N[c] = b0 * n0[c] + b1 * n1[c] + b2 * n2[c];
    }
    const double inv_n = 1.0 / std::sqrt(dot(N, N));
    for (int c = 0; c < 3; ++c) {
        N[c] *= inv_n;
        V[c] = s.eye[c] - P[c];
    }
    const double inv_v = 1.0 / std::sqrt(dot(V, V));
    for (double& c : V) c *= inv_v;
    const double flip = dot(N, V) < 0.0 ? -1.0 : 1.0;
    fb.Px[i] = float(P[0]), fb.Py[i] = float(P[1]), fb.Pz[i] = float(P[2]);
    fb.Nx[i] = float(flip * N[0]), fb.Ny[i] = float(flip * N[1]), fb.Nz[i] = float(flip * N[2]);
    fb.Vx[i] = float(V[0]), fb.Vy[i] = float(V[1]), fb.Vz[i] = float(V[2]);
    fb.material[i] = tri[6];
    fb.Ns[i] = s.ns[tri[6]];
}

}  // namespace

void peer_omp_frame(const PeerFrameScene& s, const std::uint32_t* prim, float* rgb, int threads,
                    bool poly_pow) {
    const size_t pixels = size_t(s.width) * size_t(s.height);
    const long chunks = static_cast<long>((pixels + kBlock - 1) / kBlock);
    if (threads <= 0) threads = omp_get_num_procs();
#pragma omp parallel num_threads(threads)
    {
        const unsigned saved_csr = _mm_getcsr();
        _mm_setcsr(saved_csr | 0x8040);  // FTZ | DAZ, as peer_omp_shade
        FrameBlock fb;
        Block b;
        b.Px = fb.Px, b.Py = fb.Py, b.Pz = fb.Pz, b.Nx = fb.Nx, b.Ny = fb.Ny, b.Nz = fb.Nz;
        b.Vx = fb.Vx, b.Vy = fb.Vy, b.Vz = fb.Vz, b.Ns = fb.Ns;
#pragma omp for schedule(dynamic, 16)
        for (long chunk = 0; chunk < chunks; ++chunk) {
            const size_t first = size_t(chunk) * kBlock;
            const size_t last = std::min(pixels, first + kBlock);
            int n = 0;
            for (size_t p = first; p < last; ++p) {
                float* o = rgb + p * 3;
                if (prim[p] == kMiss) {
                    o[0] = s.background[0], o[1] = s.background[1], o[2] = s.background[2];
                    continue;
                }
                fb.pixel[n] = std::uint32_t(p);
                resolve_point(s, std::uint32_t(p), prim[p], fb, n);
                ++n;
            }
            if (n == 0) continue;
#pragma omp simd
            for (int i = 0; i < n; ++i) {
                b.NoV[i] = fb.Nx[i] * fb.Vx[i] + fb.Ny[i] * fb.Vy[i] + fb.Nz[i] * fb.Vz[i];
                b.dr[i] = b.dg[i] = b.db[i] = b.sr[i] = b.sg[i] = b.sb[i] = 0.0f;
            }
            if (s.lights.phong) {
                if (poly_pow)
                    shade_block<true, true>(b, n, s.lights);
                else
                    shade_block<true, false>(b, n, s.lights);
            } else {
                if (poly_pow)
                    shade_block<false, true>(b, n, s.lights);
                else
                    shade_block<false, false>(b, n, s.lights);
            }
            for (int i = 0; i < n; ++i) {
                const std::uint32_t m = fb.material[i];
                float* o = rgb + size_t(fb.pixel[i]) * 3;
                const float sums_d[3] = {b.dr[i], b.dg[i], b.db[i]};
                const float sums_s[3] = {b.sr[i], b.sg[i], b.sb[i]};
                for (int c = 0; c < 3; ++c)
                    o[c] = s.unlit[m] != 0.0f ? s.kd[m * 3 + c]
                                              : s.base[m * 3 + c] + s.kd[m * 3 + c] * sums_d[c] +
                                                    s.ks[m * 3 + c] * sums_s[c];
            }
        }
        _mm_setcsr(saved_csr);
    }
}

void peer_omp_shade(const float* g, size_t stride, size_t count, const PeerLights& lights,
                    float* out, int threads, bool poly_pow) {
    const long blocks = static_cast<long>((count + kBlock - 1) / kBlock);
    if (threads <= 0) threads = omp_get_num_procs();
#pragma omp parallel num_threads(threads)
    {
        // Flush-to-zero and denormals-are-zero in every OpenMP thread, as a performance engineer
        // would set them: otherwise each subnormal x^Ns (and product with it) costs an Intel core a
        // microcode assist. Restored when the thread's share is done.
        const unsigned saved_csr = _mm_getcsr();
        _mm_setcsr(saved_csr | 0x8040);  // FTZ (bit 15) | DAZ (bit 6)
#pragma omp for schedule(static)
        for (long blk = 0; blk < blocks; ++blk) {
            const size_t first = static_cast<size_t>(blk) * kBlock;
            const int n = static_cast<int>(std::min<size_t>(kBlock, count - first));
            auto plane = [&](int p) { return g + size_t(p) * stride + first; };
            Block b;
            b.Px = plane(CLS_PLANE_PX);
            b.Py = plane(CLS_PLANE_PY);
            b.Pz = plane(CLS_PLANE_PZ);
            b.Nx = plane(CLS_PLANE_NX);
            b.Ny = plane(CLS_PLANE_NY);
            b.Nz = plane(CLS_PLANE_NZ);
            b.Vx = plane(CLS_PLANE_VX);
            b.Vy = plane(CLS_PLANE_VY);
            b.Vz = plane(CLS_PLANE_VZ);
            b.Ns = plane(CLS_PLANE_NS);
#pragma omp simd
            for (int i = 0; i < n; ++i) {
                b.NoV[i] = b.Nx[i] * b.Vx[i] + b.Ny[i] * b.Vy[i] + b.Nz[i] * b.Vz[i];
                b.dr[i] = b.dg[i] = b.db[i] = b.sr[i] = b.sg[i] = b.sb[i] = 0.0f;
            }
            if (lights.phong) {
                if (poly_pow)
                    shade_block<true, true>(b, n, lights);
                else
                    shade_block<true, false>(b, n, lights);
            } else {
                if (poly_pow)
                    shade_block<false, true>(b, n, lights);
                else
                    shade_block<false, false>(b, n, lights);
            }
            const float *Kdr = plane(CLS_PLANE_KDR), *Kdg = plane(CLS_PLANE_KDG),
                        *Kdb = plane(CLS_PLANE_KDB), *Ksr = plane(CLS_PLANE_KSR),
                        *Ksg = plane(CLS_PLANE_KSG), *Ksb = plane(CLS_PLANE_KSB),
                        *Br = plane(CLS_PLANE_BASER), *Bg = plane(CLS_PLANE_BASEG),
                        *Bb = plane(CLS_PLANE_BASEB), *unlit = plane(CLS_PLANE_UNLIT);
            float *R = out + first, *G = out + stride + first, *B = out + 2 * stride + first;
#pragma omp simd
            for (int i = 0; i < n; ++i) {
                bool u = unlit[i] != 0.0f;
                R[i] = u ? Kdr[i] : Br[i] + Kdr[i] * b.dr[i] + Ksr[i] * b.sr[i];
                G[i] = u ? Kdg[i] : Bg[i] + Kdg[i] * b.dg[i] + Ksg[i] * b.sg[i];
                B[i] = u ? Kdb[i] : Bb[i] + Kdb[i] * b.db[i] + Ksb[i] * b.sb[i];
            }
        }
        _mm_setcsr(saved_csr);
    }
}

}  // namespace clshade::bench
