// clshade — the software rasterizer that fills the visibility buffer. Overview in host/raster.h.
//
// Watertightness argument: every vertex is transformed and snapped once (per vertex, not per
// triangle), so two triangles sharing an edge see bit-identical endpoints; clipping computes a
// new vertex on a shared edge from the edge's inside endpoint towards its outside one, so both
// triangles get the same new vertex too. The edge functions are exact 64-bit integers, and the
// top-left rule (a pixel centre exactly on an edge belongs to the triangle for which the centre,
// nudged by (+eps, +eps^2), is inside) gives every pixel centre on a shared edge or vertex to
// exactly one triangle of a closed fan.
#include "host/raster/raster.h"

#include "common/parallel.h"
#include "common/timer.h"
#include "host/raster/coverage.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <thread>
#include <type_traits>

#if defined(__SSE2__) || defined(_M_X64)
#include <emmintrin.h>
#include <immintrin.h>
#endif

namespace clshade {
namespace {

constexpr std::int64_t kSub = std::int64_t{1} << kSubpixelBits;  // subpixel units per pixel
constexpr std::int64_t kHalfSub = kSub / 2;                      // a pixel centre's offset
constexpr int kTileShift = 5;
static_assert((1 << kTileShift) == kRasterTileSize, "tile size is a power of two");
// Guard band, in pixels either side of the image centre. Clipping there (not at the image edge)
// touches only the rare huge triangle, and bounds every snapped coordinate: |px| <= 8192 + 2^15
// pixels (images are at most 16384 wide), i.e. < 2^27.4 subpixels, so an edge function
// dx * (y - ay) - dy * (x - ax) stays below 2^58: no int64 overflow.
constexpr double kGuardPixels = 32768.0;  // 2^15
constexpr double kNearFraction = 1e-7;    // near plane, as a fraction of the scene's extent

// A vertex in homogeneous pixel space: pixel = (hx / w, hy / w); w = depth along forward.
struct Hom {
    double hx, hy, w;
};
struct Snapped {
    std::int32_t x, y;  // subpixel units; the centre of pixel (i, j) is (i*kSub + kHalfSub, ...)
};

// Outcode bits: one per clip plane, plus a bit for non-finite input.
enum : std::uint8_t {
    kOutNear = 1,
    kOutLeft = 2,
    kOutRight = 4,
    kOutTop = 8,
    kOutBottom = 16,
    kOutInvalid = 32,
    kClipPlaneCount = 5,
};

// lrint() in the default rounding mode (to nearest, ties to even), inlined: GCC calls libm's
// lrint unless -fno-math-errno, and this runs twice per vertex. cvtsd2si rounds by MXCSR, whose
// default is the same mode; the argument is always clamped far inside the int32 range.
inline std::int32_t round_to_int(double v) {
#if defined(__SSE2__) || defined(_M_X64)
    return _mm_cvtsd_si32(_mm_set_sd(v));
#else
    return static_cast<std::int32_t>(std::lrint(v));
#endif
}

struct ClipSpace {
    double kx, ky;          // view -> homogeneous pixel scale
    double half_w, half_h;  // image centre, pixels
    double near;

    Hom to_hom(const glm::vec3& p, const CameraFrame& f) const {
        glm::dvec3 d = glm::dvec3(p) - f.eye;
        double xv = glm::dot(d, f.right), yv = glm::dot(d, f.up), zv = glm::dot(d, f.forward);
        return {xv * kx + half_w * zv, -yv * ky + half_h * zv, zv};
    }
    // Signed distance to clip plane `plane` (>= 0 inside); linear in (hx, hy, w).
    double distance(int plane, const Hom& v) const {
        switch (plane) {
            case 0:
                return v.w - near;
            case 1:
                return v.hx - (half_w - kGuardPixels) * v.w;
            case 2:
                return (half_w + kGuardPixels) * v.w - v.hx;
            case 3:
                return v.hy - (half_h - kGuardPixels) * v.w;
            default:
                return (half_h + kGuardPixels) * v.w - v.hy;
        }
    }
    std::uint8_t outcode(const Hom& v) const {
        if (!std::isfinite(v.hx) || !std::isfinite(v.hy) || !std::isfinite(v.w)) return 0x3F;
        std::uint8_t code = 0;
        for (int p = 0; p < kClipPlaneCount; ++p) {
            if (!(distance(p, v) >= 0.0)) code |= static_cast<std::uint8_t>(1u << p);
        }
        return code;
    }
    // Only for vertices inside every plane: w >= near > 0, pixel within the guard band.
    Snapped snap(const Hom& v) const {
        double px =
            std::clamp(v.hx / v.w, half_w - kGuardPixels - 1.0, half_w + kGuardPixels + 1.0);
        double py =
            std::clamp(v.hy / v.w, half_h - kGuardPixels - 1.0, half_h + kGuardPixels + 1.0);
        return {round_to_int(px * static_cast<double>(kSub)),
                round_to_int(py * static_cast<double>(kSub))};
    }
};

// The vertex pass of vertices [begin, end): homogeneous pixel position, outcode, snapped position
// and depth key (1/w; `ortho`: the orthographic pass, w = 1 and the key 2 − z/ortho_range).
void transform_vertices(const glm::vec3* pos, std::size_t begin, std::size_t end,
                        const ClipSpace& cs, const CameraFrame& f, Hom* hom, std::uint8_t* code,
                        Snapped* snapped, double* inv_w, bool ortho, double ortho_range) {
    for (std::size_t i = begin; i < end; ++i) {
        const glm::dvec3 d = glm::dvec3(pos[i]) - f.eye;
        const Hom h = ortho ? Hom{glm::dot(d, f.right) * cs.kx + cs.half_w,
                                  -glm::dot(d, f.up) * cs.ky + cs.half_h, 1.0}
                            : cs.to_hom(pos[i], f);
        const std::uint8_t c = cs.outcode(h);
        hom[i] = h;
        code[i] = c;
        snapped[i] = c == 0 ? cs.snap(h) : Snapped{0, 0};
        inv_w[i] = ortho ? 2.0 - glm::dot(d, f.forward) / ortho_range : 1.0 / h.w;
    }
}

// The same four vertices at a time in AVX's 256-bit doubles, where the CPU has AVX2. Every
// operation is the scalar code's, in its order (multiplies and adds, no fused multiply-add: the
// target does not enable FMA), and cvtpd2dq rounds by MXCSR as cvtsd2si does, so the results are
// the same bits; the tail of fewer than four goes through the scalar code.
#if defined(__x86_64__) && defined(__GNUC__)
#define CLSHADE_VERTEX_AVX2 1
__attribute__((target("avx2"))) void transform_vertices_avx2(
    const glm::vec3* pos, std::size_t begin, std::size_t end, const ClipSpace& cs,
    const CameraFrame& f, Hom* hom, std::uint8_t* code, Snapped* snapped, double* inv_w, bool ortho,
    double ortho_range) {
    const __m256d range = _mm256_set1_pd(ortho_range), two = _mm256_set1_pd(2.0);
    const __m256d ex = _mm256_set1_pd(f.eye.x), ey = _mm256_set1_pd(f.eye.y),
                  ez = _mm256_set1_pd(f.eye.z);
    const __m256d rx = _mm256_set1_pd(f.right.x), ry = _mm256_set1_pd(f.right.y),
                  rz = _mm256_set1_pd(f.right.z);
    const __m256d ux = _mm256_set1_pd(f.up.x), uy = _mm256_set1_pd(f.up.y),
                  uz = _mm256_set1_pd(f.up.z);
    const __m256d fx = _mm256_set1_pd(f.forward.x), fy = _mm256_set1_pd(f.forward.y),
                  fz = _mm256_set1_pd(f.forward.z);
    const __m256d kx = _mm256_set1_pd(cs.kx), ky = _mm256_set1_pd(cs.ky);
    const __m256d hw = _mm256_set1_pd(cs.half_w), hh = _mm256_set1_pd(cs.half_h);
    const __m256d near = _mm256_set1_pd(cs.near), zero = _mm256_setzero_pd();
    const __m256d wlo = _mm256_set1_pd(cs.half_w - kGuardPixels),
                  whi = _mm256_set1_pd(cs.half_w + kGuardPixels);
    const __m256d hlo = _mm256_set1_pd(cs.half_h - kGuardPixels),
                  hhi = _mm256_set1_pd(cs.half_h + kGuardPixels);
    const __m256d xmin = _mm256_set1_pd(cs.half_w - kGuardPixels - 1.0),
                  xmax = _mm256_set1_pd(cs.half_w + kGuardPixels + 1.0);
    const __m256d ymin = _mm256_set1_pd(cs.half_h - kGuardPixels - 1.0),
                  ymax = _mm256_set1_pd(cs.half_h + kGuardPixels + 1.0);
    const __m256d sub = _mm256_set1_pd(static_cast<double>(kSub)), one = _mm256_set1_pd(1.0);
    const __m256d inf = _mm256_set1_pd(HUGE_VAL);
    const __m256d abs_mask = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffLL));
    std::size_t i = begin;
    for (; i + 4 <= end; i += 4) {
        const glm::vec3* p = pos + i;
        const __m256d px = _mm256_set_pd(p[3].x, p[2].x, p[1].x, p[0].x);
        const __m256d py = _mm256_set_pd(p[3].y, p[2].y, p[1].y, p[0].y);
        const __m256d pz = _mm256_set_pd(p[3].z, p[2].z, p[1].z, p[0].z);
        const __m256d dx = _mm256_sub_pd(px, ex), dy = _mm256_sub_pd(py, ey),
                      dz = _mm256_sub_pd(pz, ez);
        // glm::dot: (x·x' + y·y') + z·z'
        const __m256d xv = _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(dx, rx), _mm256_mul_pd(dy, ry)), _mm256_mul_pd(dz, rz));
        const __m256d yv = _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(dx, ux), _mm256_mul_pd(dy, uy)), _mm256_mul_pd(dz, uz));
        const __m256d zv = _mm256_add_pd(
            _mm256_add_pd(_mm256_mul_pd(dx, fx), _mm256_mul_pd(dy, fy)), _mm256_mul_pd(dz, fz));
        // Perspective: (xv·kx + half_w·zv, −yv·ky + half_h·zv, zv); orthographic: (xv·kx + half_w,
        // −yv·ky + half_h, 1).
        const __m256d w = ortho ? one : zv;
        const __m256d hx = _mm256_add_pd(_mm256_mul_pd(xv, kx), ortho ? hw : _mm256_mul_pd(hw, zv));
        const __m256d hy = _mm256_add_pd(_mm256_mul_pd(_mm256_xor_pd(yv, _mm256_set1_pd(-0.0)), ky),
                                         ortho ? hh : _mm256_mul_pd(hh, zv));
        // Not finite: |v| < inf fails (NaN compares false).
        const __m256d finite = _mm256_and_pd(
            _mm256_and_pd(_mm256_cmp_pd(_mm256_and_pd(hx, abs_mask), inf, _CMP_LT_OQ),
                          _mm256_cmp_pd(_mm256_and_pd(hy, abs_mask), inf, _CMP_LT_OQ)),
            _mm256_cmp_pd(_mm256_and_pd(w, abs_mask), inf, _CMP_LT_OQ));
        // outcode bit p where !(distance(p) >= 0)
        const int m0 = _mm256_movemask_pd(_mm256_cmp_pd(_mm256_sub_pd(w, near), zero, _CMP_NGE_UQ));
        const int m1 = _mm256_movemask_pd(
            _mm256_cmp_pd(_mm256_sub_pd(hx, _mm256_mul_pd(wlo, w)), zero, _CMP_NGE_UQ));
        const int m2 = _mm256_movemask_pd(
            _mm256_cmp_pd(_mm256_sub_pd(_mm256_mul_pd(whi, w), hx), zero, _CMP_NGE_UQ));
        const int m3 = _mm256_movemask_pd(
            _mm256_cmp_pd(_mm256_sub_pd(hy, _mm256_mul_pd(hlo, w)), zero, _CMP_NGE_UQ));
        const int m4 = _mm256_movemask_pd(
            _mm256_cmp_pd(_mm256_sub_pd(_mm256_mul_pd(hhi, w), hy), zero, _CMP_NGE_UQ));
        const int mf = _mm256_movemask_pd(finite);
        // snap: clamp(hx / w) and clamp(hy / w) (finite where the code is 0), × kSub, rounded
        const __m256d sx = _mm256_min_pd(_mm256_max_pd(_mm256_div_pd(hx, w), xmin), xmax);
        const __m256d sy = _mm256_min_pd(_mm256_max_pd(_mm256_div_pd(hy, w), ymin), ymax);
        const __m128i ix = _mm256_cvtpd_epi32(_mm256_mul_pd(sx, sub));
        const __m128i iy = _mm256_cvtpd_epi32(_mm256_mul_pd(sy, sub));
        const __m256d iw =
            ortho ? _mm256_sub_pd(two, _mm256_div_pd(zv, range)) : _mm256_div_pd(one, w);
        alignas(32) double ahx[4], ahy[4], aw[4], aiw[4];
        alignas(16) std::int32_t aix[4], aiy[4];
        _mm256_store_pd(ahx, hx);
        _mm256_store_pd(ahy, hy);
        _mm256_store_pd(aw, w);
        _mm256_store_pd(aiw, iw);
        _mm_store_si128(reinterpret_cast<__m128i*>(aix), ix);
        _mm_store_si128(reinterpret_cast<__m128i*>(aiy), iy);
        for (int k = 0; k < 4; ++k) {
            std::uint8_t c = 0x3F;
            if ((mf >> k) & 1)
                c = static_cast<std::uint8_t>(((m0 >> k) & 1) | (((m1 >> k) & 1) << 1) |
                                              (((m2 >> k) & 1) << 2) | (((m3 >> k) & 1) << 3) |
                                              (((m4 >> k) & 1) << 4));
            hom[i + k] = {ahx[k], ahy[k], aw[k]};
            code[i + k] = c;
            snapped[i + k] = c == 0 ? Snapped{aix[k], aiy[k]} : Snapped{0, 0};
            inv_w[i + k] = aiw[k];
        }
    }
    transform_vertices(pos, i, end, cs, f, hom, code, snapped, inv_w, ortho, ortho_range);
}

#endif

std::atomic<bool> g_vertex_avx2_allowed{true};

bool vertex_avx2() {
#ifdef CLSHADE_VERTEX_AVX2
    static const bool cpu = __builtin_cpu_supports("avx2");
    return cpu && g_vertex_avx2_allowed.load(std::memory_order_relaxed);
#else
    return false;
#endif
}

// 1/w = a*px + b*py + c over the triangle's plane (px, py in pixels): exact for the real
// triangle, whatever clipping and snapping did to its outline. Inside the triangle 1/w lies
// between its corners' values [lo, hi]; clamping to that range keeps a nearly edge-on triangle,
// whose plane is ill-conditioned, from extrapolating a wild depth onto its snapped sliver.
struct DepthPlane {
    double a = 0, b = 0, c = 0;
    double lo = 0, hi = 0;
    double at(double px, double py) const { return std::clamp(a * px + b * py + c, lo, hi); }
};

// inv_w: the corners' 1/w, computed once per vertex (only used unclipped: all w > 0).
inline bool depth_plane(const Hom& h0, const Hom& h1, const Hom& h2, const double inv_w[3],
                        DepthPlane& out) {
    glm::dvec3 p0(h0.hx, h0.hy, h0.w), p1(h1.hx, h1.hy, h1.w), p2(h2.hx, h2.hy, h2.w);
    glm::dvec3 n = glm::cross(p1 - p0, p2 - p0);
    double k = glm::dot(n, p0);  // 0: the plane passes through the eye (seen edge-on)
    if (k == 0.0) return false;
    double inv_k = 1.0 / k;
    out.a = n.x * inv_k;
    out.b = n.y * inv_k;
    out.c = n.z * inv_k;
    out.lo = std::min({inv_w[0], inv_w[1], inv_w[2]});
    out.hi = std::max({inv_w[0], inv_w[1], inv_w[2]});
    return std::isfinite(out.a) && std::isfinite(out.b) && std::isfinite(out.c);
}

// The orthographic depth mode (rasterize_depth): w = 1, so pixel = (hx, hy), and the depth key
// q (larger = nearer, linear in pixel space) is the plane through the corners' (px, py, q).
inline bool depth_plane_ortho(const Hom& h0, const Hom& h1, const Hom& h2, const double q[3],
                              DepthPlane& out) {
    glm::dvec3 p0(h0.hx, h0.hy, q[0]), p1(h1.hx, h1.hy, q[1]), p2(h2.hx, h2.hy, q[2]);
    glm::dvec3 n = glm::cross(p1 - p0, p2 - p0);
    if (n.z == 0.0) return false;  // seen edge-on
    out.a = -n.x / n.z;
    out.b = -n.y / n.z;
    out.c = glm::dot(n, p0) / n.z;
    out.lo = std::min({q[0], q[1], q[2]});
    out.hi = std::max({q[0], q[1], q[2]});
    return std::isfinite(out.a) && std::isfinite(out.b) && std::isfinite(out.c);
}

// A triangle ready for the tiles: snapped, oriented so the edge functions are positive inside.
struct TriSetup {
    std::int32_t x[3], y[3];
    std::uint16_t xmin, xmax, ymin, ymax;  // pixel-centre bounding box, clamped to the image
    std::uint32_t prim;
    DepthPlane z;
};
static_assert(sizeof(TriSetup) == 80, "binned triangles stay compact");

// One pixel of a tiny triangle, already known to be covered.
struct Fragment {
    std::uint32_t pixel;  // index inside its tile, (y % tile) * tile + x % tile
    std::uint32_t prim;
    double z;  // 1/w
};

struct Image {
    int width, height, tiles_x, tiles_y;
};

// The corners (counter-clockwise) and the clamped pixel box of a triangle setup.
inline void fill_setup(TriSetup& out, Snapped a, Snapped b, Snapped c, std::int64_t x0,
                       std::int64_t x1, std::int64_t y0, std::int64_t y1) {
    out.x[0] = a.x;
    out.y[0] = a.y;
    out.x[1] = b.x;
    out.y[1] = b.y;
    out.x[2] = c.x;
    out.y[2] = c.y;
    out.xmin = static_cast<std::uint16_t>(x0);
    out.xmax = static_cast<std::uint16_t>(x1);
    out.ymin = static_cast<std::uint16_t>(y0);
    out.ymax = static_cast<std::uint16_t>(y1);
}

// Sets up one (possibly sub-)triangle; false when its bounding box holds no pixel centre.
bool setup_triangle(Snapped a, Snapped b, Snapped c, const Image& img, TriSetup& out) {
    std::int64_t area = static_cast<std::int64_t>(b.x - a.x) * (c.y - a.y) -
                        static_cast<std::int64_t>(b.y - a.y) * (c.x - a.x);
    if (area == 0) return false;  // degenerate after snapping: covers nothing
    if (area < 0) std::swap(b, c);
    std::int64_t minx = std::min({a.x, b.x, c.x}), maxx = std::max({a.x, b.x, c.x});
    std::int64_t miny = std::min({a.y, b.y, c.y}), maxy = std::max({a.y, b.y, c.y});
    // Pixel i's centre is i*kSub + kHalfSub: the first centre >= min and the last <= max.
    // (>> on negative int64 is an arithmetic shift, i.e. floor, on every compiler we build with.)
    std::int64_t x0 = (minx - kHalfSub + kSub - 1) >> kSubpixelBits;
    std::int64_t x1 = (maxx - kHalfSub) >> kSubpixelBits;
    std::int64_t y0 = (miny - kHalfSub + kSub - 1) >> kSubpixelBits;
    std::int64_t y1 = (maxy - kHalfSub) >> kSubpixelBits;
    x0 = std::max<std::int64_t>(x0, 0);
    y0 = std::max<std::int64_t>(y0, 0);
    x1 = std::min<std::int64_t>(x1, img.width - 1);
    y1 = std::min<std::int64_t>(y1, img.height - 1);
    if (x0 > x1 || y0 > y1) return false;
    fill_setup(out, a, b, c, x0, x1, y0, y1);
    return true;
}

// Edge a->b as an incremental function over pixel centres, biased by the top-left rule so that
// "inside" is simply e >= 0.
struct Edge {
    std::int64_t value;   // at the first pixel centre of the range
    std::int64_t step_x;  // per pixel to the right
    std::int64_t step_y;  // per pixel down
};

inline Edge make_edge(std::int32_t ax, std::int32_t ay, std::int32_t bx, std::int32_t by, int px,
                      int py) {
    std::int64_t dx = static_cast<std::int64_t>(bx) - ax, dy = static_cast<std::int64_t>(by) - ay;
    // Top-left rule: a centre exactly on the edge is inside when nudging it by (+eps, +eps^2)
    // moves it inside, i.e. when dy < 0, or dy == 0 and dx > 0 (y grows down): the top and left
    // edges of a shape are in, its bottom and right edges out.
    std::int64_t bias =
        static_cast<std::int64_t>(dy < 0) | (static_cast<std::int64_t>(dy == 0) & (dx > 0));
    bias -= 1;  // branchless: 0 for a top or left edge, else -1 (the branch mispredicts on dense
                // meshes)
    std::int64_t cx = static_cast<std::int64_t>(px) * kSub + kHalfSub;
    std::int64_t cy = static_cast<std::int64_t>(py) * kSub + kHalfSub;
    return {dx * (cy - ay) - dy * (cx - ax) + bias, -dy * kSub, dx * kSub};
}

// Whether any pixel centre of [x0,x1]x[y0,y1] can be inside the triangle (conservative).
bool touches_rect(const TriSetup& t, int x0, int y0, int x1, int y1) {
    for (int e = 0; e < 3; ++e) {
        int n = e == 2 ? 0 : e + 1;
        Edge ed = make_edge(t.x[e], t.y[e], t.x[n], t.y[n], x0, y0);
        std::int64_t best = ed.value + std::max<std::int64_t>(0, ed.step_x * (x1 - x0)) +
                            std::max<std::int64_t>(0, ed.step_y * (y1 - y0));
        if (best < 0) return false;
    }
    return true;
}

// One thread's share of one tile.
struct TileBin {
    std::vector<Fragment> fragments;
    std::vector<TriSetup> triangles;
};

// A depth-only pass's output: `depth` (W × H floats, any contents) gets each covered pixel's
// depth from its winning key q, kDepthEmpty where nothing covers it (`written` says the band pass
// wrote every pixel; a pass that returns before it leaves the filling to its caller): 1/q
// (perspective) or (2 − q)·range (orthographic), kDepthEmpty where that is not a finite depth.
// of_key is non-increasing in q (1/q and 2 − q are decreasing, and rounding to float keeps order),
// so the depth of the nearest surface (the largest key) is the least of its fragments' depths:
// the depth mode keeps the least depth per pixel and needs no triangle ids for its ties.
struct DepthOut {
    float* depth = nullptr;
    bool ortho = false;
    double range = 0;
    mutable bool written = false;
    float of_key(double q) const {
        const double z = ortho ? (2.0 - q) * range : 1.0 / q;
        return q > 0.0 && std::isfinite(z) && z < kDepthEmpty ? static_cast<float>(z) : kDepthEmpty;
    }
};

// One covered pixel of a tiny triangle in the depth mode (the alpha cut-out already applied).
struct DepthFragment {
    double q;             // the depth key
    std::uint32_t pixel;  // index inside its band, (y % band) * width + x
};

// A band's fragments: a vector used as raw capacity, `count` of it in use, so that a tiny
// triangle's up to four fragments can be stored without a branch per fragment (each candidate
// written at the end, the end moved by whether it is covered).
struct DepthFragments {
    std::vector<DepthFragment> slots;
    std::size_t count = 0;
    std::size_t size() const { return count; }
    void clear() { count = 0; }
    // Room for n more at the end: a pointer to them (the storage doubles when it runs out).
    DepthFragment* tail(std::size_t n) {
        if (count + n > slots.size()) slots.resize(std::max<std::size_t>(2 * slots.size(), 1024));
        return slots.data() + count;
    }
    void push_back(const DepthFragment& f) {
        *tail(1) = f;
        ++count;
    }
    const DepthFragment* begin() const { return slots.data(); }
    const DepthFragment* end() const { return slots.data() + count; }
};

// One thread's share of one band (kRasterTileSize image rows) in the depth mode.
struct BandBin {
    DepthFragments fragments;
    std::vector<TriSetup> triangles;
};

// Where triangle setup puts its work, per thread. TileBinner (coverage counting, the visibility
// buffer): 32×32 tiles, each resolved whole in local buffers with the triangle ids. BandBinner
// (the depth mode): 32-row bands of the output itself, fragments carrying their depth key (the
// alpha cut-out already applied), so the band pass is a least-depth merge straight into the map
// with no ids and no conversion pass over it; a band's rows (a 2048-wide map: 256 KB) stay in
// cache while it is merged, and a thread appends to a few dozen band lists rather than thousands
// of tile lists.
template <bool kCounting>
struct TileBinnerOf {
    static constexpr bool kCount = kCounting;
    std::vector<TileBin>& bins;
    const Image& img;
    void fragment(int x, int y, double z, std::uint32_t prim) {
        Fragment f;
        f.z = z;
        f.prim = prim;
        f.pixel = static_cast<std::uint32_t>(((y & (kRasterTileSize - 1)) << kTileShift) |
                                             (x & (kRasterTileSize - 1)));
        bins[static_cast<std::size_t>(y >> kTileShift) * img.tiles_x + (x >> kTileShift)]
            .fragments.push_back(f);
    }
    void triangle(const TriSetup& t);
};
using TileBinner = TileBinnerOf<false>;
using CountBinner = TileBinnerOf<true>;
struct BandBinner {
    static constexpr bool kCount = false;
    std::vector<BandBin>& bands;
    const Image& img;
    const DepthOut& out;
    const CoverageTest* cov;
    void fragment(int x, int y, double q, std::uint32_t prim) {
        if (cov && cov->tested(prim) && !cov->keeps(prim, x, y)) return;
        bands[static_cast<std::size_t>(y >> kTileShift)].fragments.push_back(
            {q, static_cast<std::uint32_t>((y & (kRasterTileSize - 1)) * img.width + x)});
    }
    // The covered ones of the pixels (px, py), (px + 1, py), (px, py + 1), (px + 1, py + 1) (bits
    // 0 … 3 of `mask`), all in one band and none tested for a cut-out, without a branch per pixel:
    // false (nothing stored) where that does not hold, for fragment() one by one.
    bool quad(int px, int py, unsigned mask, const DepthPlane& zp, std::uint32_t prim) {
        if ((cov && cov->tested(prim)) ||
            ((py & (kRasterTileSize - 1)) == kRasterTileSize - 1 && (mask & 12u) != 0))
            return false;
        DepthFragments& f = bands[static_cast<std::size_t>(py >> kTileShift)].fragments;
        DepthFragment* p = f.tail(4);
        const auto at = static_cast<std::uint32_t>((py & (kRasterTileSize - 1)) * img.width + px);
        const auto w = static_cast<std::uint32_t>(img.width);
        std::size_t n = 0;
        p[n] = {zp.at(px + 0.5, py + 0.5), at};
        n += mask & 1u;
        p[n] = {zp.at(px + 1.5, py + 0.5), at + 1};
        n += (mask >> 1) & 1u;
        p[n] = {zp.at(px + 0.5, py + 1.5), at + w};
        n += (mask >> 2) & 1u;
        p[n] = {zp.at(px + 1.5, py + 1.5), at + w + 1};
        n += (mask >> 3) & 1u;
        f.count += n;
        return true;
    }
    void triangle(const TriSetup& t);
};

// The depth plane of the triangle being set up, computed only once something needs it.
struct LazyPlane {
    LazyPlane(const Hom* a, const Hom* b, const Hom* c, double inv_a, double inv_b, double inv_c)
        : h{a, b, c}, inv_w{inv_a, inv_b, inv_c} {}
    const Hom* h[3];
    double inv_w[3];
    bool done = false, ok = false;
    bool ortho = false;    // the orthographic depth mode: inv_w holds the depth keys q
    bool clipped = false;  // then [lo, hi] comes from the clipped polygon's corners
    double clipped_lo = 0, clipped_hi = 0;
    DepthPlane plane;

    bool get(DepthPlane& out) {
        if (!done) {
            ok = ortho ? depth_plane_ortho(*h[0], *h[1], *h[2], inv_w, plane)
                       : depth_plane(*h[0], *h[1], *h[2], inv_w, plane);
            if (clipped) {
                plane.lo = clipped_lo;
                plane.hi = clipped_hi;
            }
            done = true;
        }
        out = plane;
        return ok;
    }
};

template <bool kCounting>
void TileBinnerOf<kCounting>::triangle(const TriSetup& t) {
    int tx0 = t.xmin >> kTileShift, tx1 = t.xmax >> kTileShift;
    int ty0 = t.ymin >> kTileShift, ty1 = t.ymax >> kTileShift;
    if (tx0 == tx1 && ty0 == ty1) {
        bins[static_cast<std::size_t>(ty0) * img.tiles_x + tx0].triangles.push_back(t);
        return;
    }
    for (int ty = ty0; ty <= ty1; ++ty) {
        int py0 = std::max<int>(t.ymin, ty << kTileShift);
        int py1 = std::min<int>(t.ymax, ((ty + 1) << kTileShift) - 1);
        for (int tx = tx0; tx <= tx1; ++tx) {
            int px0 = std::max<int>(t.xmin, tx << kTileShift);
            int px1 = std::min<int>(t.xmax, ((tx + 1) << kTileShift) - 1);
            if (touches_rect(t, px0, py0, px1, py1)) {
                bins[static_cast<std::size_t>(ty) * img.tiles_x + tx].triangles.push_back(t);
            }
        }
    }
}

void BandBinner::triangle(const TriSetup& t) {
    int ty0 = t.ymin >> kTileShift, ty1 = t.ymax >> kTileShift;
    if (ty0 == ty1) {
        bands[static_cast<std::size_t>(ty0)].triangles.push_back(t);
        return;
    }
    for (int ty = ty0; ty <= ty1; ++ty) {
        int py0 = std::max<int>(t.ymin, ty << kTileShift);
        int py1 = std::min<int>(t.ymax, ((ty + 1) << kTileShift) - 1);
        if (touches_rect(t, t.xmin, py0, t.xmax, py1))
            bands[static_cast<std::size_t>(ty)].triangles.push_back(t);
    }
}

// Emits a set-up triangle: a tiny one as fragments, any other into the tiles or bands it touches.
template <class Binner>
void emit_triangle(TriSetup& t, LazyPlane& z, Binner& out) {
    constexpr bool kCount = Binner::kCount;
    if (t.xmax - t.xmin <= 1 && t.ymax - t.ymin <= 1) {
        Edge e0 = make_edge(t.x[0], t.y[0], t.x[1], t.y[1], t.xmin, t.ymin);
        Edge e1 = make_edge(t.x[1], t.y[1], t.x[2], t.y[2], t.xmin, t.ymin);
        Edge e2 = make_edge(t.x[2], t.y[2], t.x[0], t.y[0], t.xmin, t.ymin);
        for (int y = t.ymin; y <= t.ymax; ++y) {
            std::int64_t w0 = e0.value, w1 = e1.value, w2 = e2.value;
            for (int x = t.xmin; x <= t.xmax; ++x) {
                if ((w0 | w1 | w2) >= 0) {
                    double zf = 0.0;
                    if (!kCount) {
                        if (!z.get(t.z)) return;
                        zf = t.z.at(x + 0.5, y + 0.5);
                    }
                    out.fragment(x, y, zf, t.prim);
                }
                w0 += e0.step_x;
                w1 += e1.step_x;
                w2 += e2.step_x;
            }
            e0.value += e0.step_y;
            e1.value += e1.step_y;
            e2.value += e2.step_y;
        }
        return;
    }
    if (!kCount && !z.get(t.z)) return;
    out.triangle(t);
}

// A clipped polygon's vertex: its homogeneous position and, for an original vertex, its index
// (so it reuses the per-vertex snap that neighbouring triangles see).
struct PolyVertex {
    Hom h;
    std::int64_t original;  // -1 for a vertex made by clipping
};

// Clips the triangle against the planes in `planes` (Sutherland-Hodgman), then fans the convex
// result into sub-triangles that all carry the original's depth plane and index.
template <class Binner>
void clip_and_emit(const std::uint32_t v[3], std::uint8_t planes, const Hom* hom,
                   const Snapped* snapped, const ClipSpace& cs, LazyPlane& z, std::uint32_t prim,
                   const Image& img, Binner& sink) {
    constexpr int kMax = 3 + kClipPlaneCount + 1;
    PolyVertex buf[2][kMax];
    int n = 3;
    for (int i = 0; i < 3; ++i) buf[0][i] = {hom[v[i]], static_cast<std::int64_t>(v[i])};
    int cur = 0;
    for (int p = 0; p < kClipPlaneCount; ++p) {
        if (!(planes & (1u << p))) continue;
        const PolyVertex* in = buf[cur];
        PolyVertex* out = buf[cur ^ 1];
        int m = 0;
        for (int i = 0; i < n; ++i) {
            const PolyVertex& a = in[i];
            const PolyVertex& b = in[i + 1 == n ? 0 : i + 1];
            double da = cs.distance(p, a.h), db = cs.distance(p, b.h);
            bool a_in = da >= 0.0, b_in = db >= 0.0;
            if (a_in) out[m++] = a;
            if (a_in != b_in) {
                // Always interpolate from the inside endpoint, so a shared edge clips to the
                // same point in both of its triangles.
                const PolyVertex& s = a_in ? a : b;
                const PolyVertex& o = a_in ? b : a;
                double ds = a_in ? da : db, dout = a_in ? db : da;
                double t = ds / (ds - dout);
                out[m++] = {{s.h.hx + t * (o.h.hx - s.h.hx), s.h.hy + t * (o.h.hy - s.h.hy),
                             s.h.w + t * (o.h.w - s.h.w)},
                            -1};
            }
        }
        n = m;
        cur ^= 1;
        if (n < 3) return;
    }
    Snapped s[kMax];
    for (int i = 0; i < n; ++i) {
        const PolyVertex& pv = buf[cur][i];
        if (!(pv.h.w > 0.0) || !std::isfinite(pv.h.hx) || !std::isfinite(pv.h.hy))
            return;  // paranoia
        double inv_w = 1.0 / pv.h.w;
        z.clipped_lo = i == 0 ? inv_w : std::min(z.clipped_lo, inv_w);
        z.clipped_hi = i == 0 ? inv_w : std::max(z.clipped_hi, inv_w);
        s[i] = pv.original >= 0 ? snapped[static_cast<std::size_t>(pv.original)] : cs.snap(pv.h);
    }
    z.clipped = !z.ortho;  // ortho: w = 1 everywhere, the unclipped corners' q range stays
    for (int i = 1; i + 1 < n; ++i) {
        TriSetup t;
        if (!setup_triangle(s[0], s[i], s[i + 1], img, t)) continue;
        t.prim = prim;
        emit_triangle(t, z, sink);
    }
}

// Rasterizes one set-up triangle into a tile's local buffers. kCount: count coverage; otherwise
// depth-test against (zbuf, ids): nearer (larger 1/w) wins, an exact tie goes to the lower index.
template <bool kCount>
inline void raster_tile_triangle(const TriSetup& t, int tile_x0, int tile_y0, int tile_x1,
                                 int tile_y1, double* zbuf, std::uint32_t* ids,
                                 const CoverageTest* cov) {
    if (cov && !cov->tested(t.prim)) cov = nullptr;  // every fragment of it is kept
    int x0 = std::max<int>(t.xmin, tile_x0), x1 = std::min<int>(t.xmax, tile_x1);
    int y0 = std::max<int>(t.ymin, tile_y0), y1 = std::min<int>(t.ymax, tile_y1);
    if (x0 > x1 || y0 > y1) return;
    Edge e0 = make_edge(t.x[0], t.y[0], t.x[1], t.y[1], x0, y0);
    Edge e1 = make_edge(t.x[1], t.y[1], t.x[2], t.y[2], x0, y0);
    Edge e2 = make_edge(t.x[2], t.y[2], t.x[0], t.y[0], x0, y0);
    for (int y = y0; y <= y1; ++y) {
        std::int64_t w0 = e0.value, w1 = e1.value, w2 = e2.value;
        int row = ((y - tile_y0) << kTileShift) - tile_x0;
        double zrow = t.z.a * (x0 + 0.5) + t.z.b * (y + 0.5) + t.z.c;
        for (int x = x0; x <= x1; ++x) {
            if ((w0 | w1 | w2) >= 0) {
                int i = row + x;
                if constexpr (kCount) {
                    ids[i] += 1;
                } else {
                    double z = std::clamp(zrow + t.z.a * (x - x0), t.z.lo, t.z.hi);
                    if ((z > zbuf[i] || (z == zbuf[i] && t.prim < ids[i])) &&
                        (!cov || cov->keeps(t.prim, x, y))) {
                        zbuf[i] = z;
                        ids[i] = t.prim;
                    }
                }
            }
            w0 += e0.step_x;
            w1 += e1.step_x;
            w2 += e2.step_x;
        }
        e0.value += e0.step_y;
        e1.value += e1.step_y;
        e2.value += e2.step_y;
    }
}

// The pixels x0 + k, k in [lo, hi), where edge e (its value at x0) is >= 0 on this row.
inline void edge_span(const Edge& e, std::int64_t value, std::int64_t& lo, std::int64_t& hi) {
    if (e.step_x > 0) {  // inside from the first k with value + k·step >= 0 on
        if (value < 0) lo = std::max(lo, (-value + e.step_x - 1) / e.step_x);
    } else if (e.step_x < 0) {  // inside up to the last k with value + k·step >= 0
        hi = value < 0 ? lo : std::min(hi, value / -e.step_x + 1);
    } else if (value < 0) {
        hi = lo;
    }
}

// min(current, DepthOut::of_key(q)) without branches, given z = of_key's depth of q.
inline float least_depth(float current, double q, double z) {
    const bool ok = (q > 0.0) & (z < double(kDepthEmpty)) & (z > -HUGE_VAL);
    const float d = static_cast<float>(ok ? z : double(kDepthEmpty));
    return d < current ? d : current;
}

// Boxes narrower than this are rasterized centre by centre, wider ones span by span.
constexpr int kSpanMinWidth = 8;

// Rasterizes one set-up triangle into band rows [band_y0, band_y1] of the depth output (`rows`:
// the band's first row, `width` floats a row), keeping the least depth. A wide box's rows are
// filled span by span, each row's covered span from the three edge functions exactly (the same
// pixels as testing each centre), in an inner loop without branches that the compiler
// vectorizes. Either way the depth plane is walked from the start of each 32-pixel tile column,
// as the tile pass of the visibility buffer walks it, so both modes compute the same keys bit for
// bit.
inline void raster_band_triangle(const TriSetup& t, int band_y0, int band_y1, float* rows,
                                 int width, const DepthOut& out, const CoverageTest* cov) {
    if (cov && !cov->tested(t.prim)) cov = nullptr;  // every fragment of it is kept
    const int y0 = std::max<int>(t.ymin, band_y0), y1 = std::min<int>(t.ymax, band_y1);
    if (y0 > y1) return;
    const int x0 = t.xmin, x1 = t.xmax;
    Edge e[3] = {make_edge(t.x[0], t.y[0], t.x[1], t.y[1], x0, y0),
                 make_edge(t.x[1], t.y[1], t.x[2], t.y[2], x0, y0),
                 make_edge(t.x[2], t.y[2], t.x[0], t.y[0], x0, y0)};
    const double a = t.z.a, lo_z = t.z.lo, hi_z = t.z.hi;
    const bool ortho = out.ortho;
    const double range = out.range;
    if (x1 - x0 < kSpanMinWidth) {
        // Narrow: each centre tested (three divisions a row would cost more than the pixels).
        for (int y = y0; y <= y1; ++y) {
            std::int64_t w0 = e[0].value, w1 = e[1].value, w2 = e[2].value;
            float* row = rows + static_cast<std::ptrdiff_t>(y - band_y0) * width;
            int seg_x0 = x0;
            double zrow = a * (seg_x0 + 0.5) + t.z.b * (y + 0.5) + t.z.c;
            for (int x = x0; x <= x1; ++x) {
                if ((x & (kRasterTileSize - 1)) == 0 && x != seg_x0) {  // a new tile column
                    seg_x0 = x;
                    zrow = a * (seg_x0 + 0.5) + t.z.b * (y + 0.5) + t.z.c;
                }
                if ((w0 | w1 | w2) >= 0) {
                    const float d = out.of_key(std::clamp(zrow + a * (x - seg_x0), lo_z, hi_z));
                    if (d < row[x] && (!cov || cov->keeps(t.prim, x, y))) row[x] = d;
                }
                w0 += e[0].step_x;
                w1 += e[1].step_x;
                w2 += e[2].step_x;
            }
            for (Edge& ed : e) ed.value += ed.step_y;
        }
        return;
    }
    for (int y = y0; y <= y1; ++y) {
        std::int64_t lo = 0, hi = x1 - x0 + 1;
        for (int k = 0; k < 3; ++k) edge_span(e[k], e[k].value + (y - y0) * e[k].step_y, lo, hi);
        float* row = rows + static_cast<std::ptrdiff_t>(y - band_y0) * width;
        const double zy = t.z.b * (y + 0.5);
        for (int xs = x0 + static_cast<int>(lo); xs < x0 + hi;) {
            // One tile column's part of the span: the plane walked from its first pixel.
            const int seg_x0 = std::max(xs & ~(kRasterTileSize - 1), x0);
            const int xe =
                std::min<int>(x0 + static_cast<int>(hi), (xs | (kRasterTileSize - 1)) + 1);
            const double zrow = a * (seg_x0 + 0.5) + zy + t.z.c;  // as the tile pass adds it
            if (cov) {
                for (int x = xs; x < xe; ++x) {
                    const float d = out.of_key(std::clamp(zrow + a * (x - seg_x0), lo_z, hi_z));
                    if (d < row[x] && cov->keeps(t.prim, x, y)) row[x] = d;
                }
            } else if (ortho) {
                for (int x = xs; x < xe; ++x) {
                    const double q = std::min(std::max(zrow + a * (x - seg_x0), lo_z), hi_z);
                    row[x] = least_depth(row[x], q, (2.0 - q) * range);
                }
            } else {
                for (int x = xs; x < xe; ++x) {
                    const double q = std::min(std::max(zrow + a * (x - seg_x0), lo_z), hi_z);
                    row[x] = least_depth(row[x], q, 1.0 / q);
                }
            }
            xs = xe;
        }
    }
}

// Per-vertex and per-tile buffers, kept by the calling thread from one call to the next: at a
// million triangles, fresh allocations cost more in page faults and vector regrowth than the
// work they hold. Only capacity is carried over; every call overwrites or clears what it uses.
struct Workspace {
    std::vector<Hom> hom;
    std::vector<Snapped> snapped;
    std::vector<std::uint8_t> code;
    std::vector<double> inv_w;
    std::vector<std::vector<TileBin>> bins;   // [thread][tile]
    std::vector<std::vector<BandBin>> bands;  // [thread][band], the depth mode
};

Workspace& workspace() {
    thread_local Workspace ws;
    return ws;
}

// The orthographic projection of the depth mode: pixel = (x·scale + W/2, H/2 − y·scale) in the
// frame's (right, up), depth key q = 2 − z/range (z along forward, in [0, range] for the scene).
struct OrthoProjection {
    double scale, range;
};

// The whole pipeline. Binner: TileBinner (the visibility buffer), CountBinner (coverage counting,
// no depth) or BandBinner (the depth mode: depth_out gets every covered pixel's depth, no ids are
// returned). ortho: the orthographic projection instead of the frame's perspective.
template <class Binner>
std::vector<std::uint32_t> run_pipeline(const Scene& scene, const CameraFrame& f,
                                        int requested_threads, RasterStats* stats,
                                        const CoverageTest* cov = nullptr,
                                        const DepthOut* depth_out = nullptr,
                                        const OrthoProjection* ortho = nullptr) {
    constexpr bool kCount = Binner::kCount;
    constexpr bool kDepth = std::is_same_v<Binner, BandBinner>;
    if (kDepth != (depth_out != nullptr)) throw std::logic_error("run_pipeline: depth output");
    if (cov && !cov->any()) cov = nullptr;
    const int W = f.width, H = f.height;
    if (W <= 0 || H <= 0) return {};
    const Image img{W, H, (W + kRasterTileSize - 1) >> kTileShift,
                    (H + kRasterTileSize - 1) >> kTileShift};
    const int threads = resolve_threads(requested_threads);
    // A depth-only pass returns no triangle ids (nothing reads them).
    std::vector<std::uint32_t> result(kDepth ? 0 : static_cast<std::size_t>(W) * H,
                                      kCount ? 0u : VisibilityBuffer::kMiss);
    if (scene.triangles.empty()) return result;
    Stopwatch clock;

    ClipSpace cs;
    cs.half_w = 0.5 * W;
    cs.half_h = 0.5 * H;
    cs.kx = cs.half_w / f.tan_half_x;
    cs.ky = cs.half_h / f.tan_half_y;
    // The near plane scales with the scene's extent as the eye sees it (its bounds when the
    // loader filled them in, else a pass over the vertices).
    // It must stay far above the rounding of w (1e-16 of the extent), or clipping could not
    // resolve it; non-finite vertices are culled anyway and do not count.
    double extent = 0.0;
    if (!scene.bounds.empty) {
        for (int corner = 0; corner < 8; ++corner) {
            glm::dvec3 p((corner & 1) ? scene.bounds.max.x : scene.bounds.min.x,
                         (corner & 2) ? scene.bounds.max.y : scene.bounds.min.y,
                         (corner & 4) ? scene.bounds.max.z : scene.bounds.min.z);
            extent = std::max(extent, glm::length(p - f.eye));
        }
    }
    if (scene.bounds.empty || !std::isfinite(extent)) {
        extent = 0.0;
        for (const glm::vec3& p : scene.positions) {
            double d = glm::length(glm::dvec3(p) - f.eye);
            if (std::isfinite(d)) extent = std::max(extent, d);
        }
    }
    if (!(extent > 0.0)) return result;  // every vertex at the eye: nothing can be seen
    cs.near = kNearFraction * extent;
    if (ortho) {
        cs.kx = cs.ky = ortho->scale;
        cs.near = 0.5;  // w = 1 for every vertex: the near plane never clips
    }

    // 1. Vertices to homogeneous pixel space, outcodes, snapped pixel positions.
    const std::size_t nv = scene.positions.size();
    Workspace& ws = workspace();
    if (ws.hom.size() < nv) {
        ws.hom.resize(nv);
        ws.snapped.resize(nv);
        ws.code.resize(nv);
        ws.inv_w.resize(nv);  // 1/w, for the unclipped depth range
    }
    Hom* const hom = ws.hom.data();
    Snapped* const snapped = ws.snapped.data();
    std::uint8_t* const code = ws.code.data();
    double* const inv_w = ws.inv_w.data();
    parallel_run(threads, [&](int t) {
        std::size_t begin = nv * t / threads, end = nv * (t + 1) / threads;
        const bool o = ortho != nullptr;
        const double range = o ? ortho->range : 0.0;
#ifdef CLSHADE_VERTEX_AVX2
        if (vertex_avx2()) {
            transform_vertices_avx2(scene.positions.data(), begin, end, cs, f, hom, code, snapped,
                                    inv_w, o, range);
            return;
        }
#endif
        transform_vertices(scene.positions.data(), begin, end, cs, f, hom, code, snapped, inv_w, o,
                           range);
    });
    if (stats) stats->transform_ms = clock.ms();
    clock.restart();

    // 2. Triangle setup, clipping and binning, per thread over contiguous triangle ranges.
    const std::size_t nt = scene.triangles.size();
    const std::size_t ntiles = static_cast<std::size_t>(img.tiles_x) * img.tiles_y;
    std::vector<std::vector<TileBin>>& bins = ws.bins;
    std::vector<std::vector<BandBin>>& bands = ws.bands;
    // Exactly one list per thread: stage 3 reads every thread's bins.
    if constexpr (kDepth) {
        bands.resize(static_cast<std::size_t>(threads));
    } else {
        bins.resize(static_cast<std::size_t>(threads));
    }
    // Triangles in chunks handed out dynamically (the result does not depend on which thread
    // bins which triangle: the depth test is a total order on (1/w, index)).
    constexpr std::size_t kChunk = 4096;
    std::atomic<std::size_t> next_chunk{0};
    const Triangle* tris = scene.triangles.data();
    const Snapped* snap = snapped;
    const std::uint8_t* codes = code;
    auto setup = [&](auto& out) {
        for (;;) {
            const std::size_t begin = next_chunk.fetch_add(kChunk, std::memory_order_relaxed);
            if (begin >= nt) break;
            const std::size_t end = std::min(begin + kChunk, nt);
            for (std::size_t i = begin; i < end; ++i) {
                const std::uint32_t* v = tris[i].vertex;
                const std::uint32_t v0 = v[0], v1 = v[1], v2 = v[2];
                if (v0 >= nv || v1 >= nv || v2 >= nv) continue;
                const std::uint8_t c0 = codes[v0], c1 = codes[v1], c2 = codes[v2];
                const auto prim = static_cast<std::uint32_t>(i);
                if ((c0 | c1 | c2) == 0) {
                    // The common case, inline: the pixel-centre bounding box first (most triangles
                    // of a dense mesh hold no centre), then the orientation; the same tests as
                    // setup_triangle, in the other order.
                    Snapped sa = snap[v0], sb = snap[v1], sc = snap[v2];
                    const std::int64_t minx = std::min({sa.x, sb.x, sc.x}),
                                       maxx = std::max({sa.x, sb.x, sc.x});
                    const std::int64_t miny = std::min({sa.y, sb.y, sc.y}),
                                       maxy = std::max({sa.y, sb.y, sc.y});
                    const std::int64_t x0 =
                        std::max<std::int64_t>((minx - kHalfSub + kSub - 1) >> kSubpixelBits, 0);
                    const std::int64_t x1 =
                        std::min<std::int64_t>((maxx - kHalfSub) >> kSubpixelBits, W - 1);
                    const std::int64_t y0 =
                        std::max<std::int64_t>((miny - kHalfSub + kSub - 1) >> kSubpixelBits, 0);
                    const std::int64_t y1 =
                        std::min<std::int64_t>((maxy - kHalfSub) >> kSubpixelBits, H - 1);
                    if (x0 > x1 || y0 > y1) continue;
                    const std::int64_t area =
                        static_cast<std::int64_t>(sb.x - sa.x) * (sc.y - sa.y) -
                        static_cast<std::int64_t>(sb.y - sa.y) * (sc.x - sa.x);
                    if (area == 0) continue;
                    if (area < 0) std::swap(sb, sc);
                    if (x1 - x0 <= 1 && y1 - y0 <= 1) {
                        // At most 2x2 pixel centres in the box (nearly every triangle of a dense
                        // mesh that is not rejected above): emit_triangle's tiny path, inline and
                        // with the coverage of the (up to) four centres found without branches.
                        const int px = static_cast<int>(x0), py = static_cast<int>(y0);
                        const Edge e0 = make_edge(sa.x, sa.y, sb.x, sb.y, px, py);
                        const Edge e1 = make_edge(sb.x, sb.y, sc.x, sc.y, px, py);
                        const Edge e2 = make_edge(sc.x, sc.y, sa.x, sa.y, px, py);
                        const bool wide = x1 > x0, tall = y1 > y0;
                        unsigned mask =
                            static_cast<unsigned>((e0.value | e1.value | e2.value) >= 0);
                        mask |= static_cast<unsigned>(
                                    wide & (((e0.value + e0.step_x) | (e1.value + e1.step_x) |
                                             (e2.value + e2.step_x)) >= 0))
                                << 1;
                        mask |= static_cast<unsigned>(
                                    tall & (((e0.value + e0.step_y) | (e1.value + e1.step_y) |
                                             (e2.value + e2.step_y)) >= 0))
                                << 2;
                        mask |= static_cast<unsigned>(wide & tall &
                                                      (((e0.value + e0.step_x + e0.step_y) |
                                                        (e1.value + e1.step_x + e1.step_y) |
                                                        (e2.value + e2.step_x + e2.step_y)) >= 0))
                                << 3;
                        if (mask == 0) continue;
                        DepthPlane zp;
                        if constexpr (!kCount) {
                            const double iw[3] = {inv_w[v0], inv_w[v1], inv_w[v2]};
                            if (!(ortho ? depth_plane_ortho(hom[v0], hom[v1], hom[v2], iw, zp)
                                        : depth_plane(hom[v0], hom[v1], hom[v2], iw, zp)))
                                continue;
                        }
                        if constexpr (kDepth) {
                            if (out.quad(px, py, mask, zp, prim)) continue;
                        }
                        do {
                            const int bit = (mask & 1u) ? 0 : (mask & 2u) ? 1 : (mask & 4u) ? 2 : 3;
                            mask &= mask - 1;
                            const int x = px + (bit & 1), y = py + (bit >> 1);
                            out.fragment(x, y, kCount ? 0.0 : zp.at(x + 0.5, y + 0.5), prim);
                        } while (mask != 0);
                        continue;
                    }
                    TriSetup ts;
                    fill_setup(ts, sa, sb, sc, x0, x1, y0, y1);
                    ts.prim = prim;
                    LazyPlane z(&hom[v0], &hom[v1], &hom[v2], inv_w[v0], inv_w[v1], inv_w[v2]);
                    z.ortho = ortho != nullptr;
                    emit_triangle(ts, z, out);
                    continue;
                }
                if ((c0 & c1 & c2) != 0 || ((c0 | c1 | c2) & kOutInvalid))
                    continue;  // wholly outside
                LazyPlane z(&hom[v0], &hom[v1], &hom[v2], inv_w[v0], inv_w[v1], inv_w[v2]);
                z.ortho = ortho != nullptr;
                clip_and_emit(v, static_cast<std::uint8_t>(c0 | c1 | c2), hom, snapped, cs, z, prim,
                              img, out);
            }
        }
    };
    parallel_run(threads, [&](int t) {
        const auto clear = [](auto& lists, std::size_t n) {
            lists.resize(n);
            for (auto& l : lists) {
                l.fragments.clear();
                l.triangles.clear();
            }
        };
        if constexpr (kDepth) {
            std::vector<BandBin>& b = bands[static_cast<std::size_t>(t)];
            clear(b, static_cast<std::size_t>(img.tiles_y));
            BandBinner out{b, img, *depth_out, cov};
            setup(out);
        } else {
            std::vector<TileBin>& b = bins[static_cast<std::size_t>(t)];
            clear(b, ntiles);
            Binner out{b, img};
            setup(out);
        }
    });
    if (stats) {
        stats->setup_ms = clock.ms();
        stats->fragments = stats->tile_triangles = 0;
        const auto add = [stats](const auto& per_thread_lists) {
            for (const auto& per_thread : per_thread_lists) {
                for (const auto& l : per_thread) {
                    stats->fragments += l.fragments.size();
                    stats->tile_triangles += l.triangles.size();
                }
            }
        };
        kDepth ? add(bands) : add(bins);
    }
    clock.restart();

    if constexpr (kDepth) {
        // 3. Bands, handed out dynamically; each is merged whole by one thread into its rows.
        std::atomic<std::size_t> next_band{0};
        parallel_run(threads, [&](int) {
            for (;;) {
                const std::size_t band = next_band.fetch_add(1, std::memory_order_relaxed);
                if (band >= static_cast<std::size_t>(img.tiles_y)) break;
                const int y0 = static_cast<int>(band) << kTileShift;
                const int y1 = std::min(y0 + kRasterTileSize, H) - 1;
                float* rows = depth_out->depth + static_cast<std::ptrdiff_t>(y0) * W;
                std::fill(rows, rows + static_cast<std::ptrdiff_t>(y1 - y0 + 1) * W, kDepthEmpty);
                for (const auto& per_thread : bands) {
                    const BandBin& bb = per_thread[band];
                    for (const DepthFragment& fr : bb.fragments)
                        rows[fr.pixel] = std::min(rows[fr.pixel], depth_out->of_key(fr.q));
                    for (const TriSetup& t : bb.triangles)
                        raster_band_triangle(t, y0, y1, rows, W, *depth_out, cov);
                }
            }
        });
        depth_out->written = true;
        if (stats) stats->raster_ms = clock.ms();
        return result;
    }

    // 3. Tiles, handed out dynamically; each is resolved whole by one thread in local buffers.
    std::atomic<std::size_t> next_tile{0};
    parallel_run(threads, [&](int) {
        double zbuf[kRasterTileSize * kRasterTileSize];
        std::uint32_t ids[kRasterTileSize * kRasterTileSize];
        for (;;) {
            std::size_t tile = next_tile.fetch_add(1, std::memory_order_relaxed);
            if (tile >= ntiles) break;
            bool any = false;
            for (const auto& per_thread : bins) {
                any = any || !per_thread[tile].fragments.empty() ||
                      !per_thread[tile].triangles.empty();
            }
            if (!any) continue;  // the result already says "nothing here"
            int tx = static_cast<int>(tile % img.tiles_x),
                ty = static_cast<int>(tile / img.tiles_x);
            int x0 = tx << kTileShift, y0 = ty << kTileShift;
            int x1 = std::min(x0 + kRasterTileSize, W) - 1,
                y1 = std::min(y0 + kRasterTileSize, H) - 1;
            std::fill(std::begin(zbuf), std::end(zbuf), 0.0);
            std::fill(std::begin(ids), std::end(ids), kCount ? 0u : VisibilityBuffer::kMiss);
            for (const auto& per_thread : bins) {
                const TileBin& tb = per_thread[tile];
                for (const Fragment& fr : tb.fragments) {
                    if constexpr (kCount) {
                        ids[fr.pixel] += 1;
                    } else if ((fr.z > zbuf[fr.pixel] ||
                                (fr.z == zbuf[fr.pixel] && fr.prim < ids[fr.pixel])) &&
                               (!cov || !cov->tested(fr.prim) ||
                                cov->keeps(fr.prim, x0 + int(fr.pixel & (kRasterTileSize - 1)),
                                           y0 + int(fr.pixel >> kTileShift)))) {
                        zbuf[fr.pixel] = fr.z;
                        ids[fr.pixel] = fr.prim;
                    }
                }
                for (const TriSetup& t : tb.triangles) {
                    raster_tile_triangle<kCount>(t, x0, y0, x1, y1, zbuf, ids, cov);
                }
            }
            for (int y = y0; y <= y1; ++y) {
                const std::uint32_t* row = ids + ((y - y0) << kTileShift);
                std::copy(row, row + (x1 - x0 + 1),
                          result.begin() + static_cast<std::ptrdiff_t>(y) * W + x0);
            }
        }
    });
    if (stats) stats->raster_ms = clock.ms();
    return result;
}

}  // namespace

bool use_avx2_vertex_pass(bool on) { return g_vertex_avx2_allowed.exchange(on); }
bool avx2_vertex_pass_active() { return vertex_avx2(); }

VisibilityBuffer rasterize(const Scene& scene, const CameraFrame& frame,
                           const RasterOptions& options, RasterStats* stats) {
    VisibilityBuffer vb;
    vb.width = std::max(frame.width, 0);
    vb.height = std::max(frame.height, 0);
    if (options.coverage) {
        vb.prim = run_pipeline<TileBinner>(scene, frame, options.threads, stats, options.coverage);
    } else {
        const AlphaCutout cutout(scene, frame);  // tests nothing when the scene has no map_d
        vb.prim = run_pipeline<TileBinner>(scene, frame, options.threads, stats, &cutout);
    }
    return vb;
}

VisibilityBuffer rasterize(const Scene& scene, const RasterOptions& options) {
    return rasterize(scene, make_camera_frame(scene.camera), options);
}

namespace {

// The depth-only pass into `depth` (resolution² floats, any contents: every texel is written).
void depth_pass(const Scene& scene, const DepthView& view, float* depth,
                const RasterOptions& options, RasterStats* stats) {
    CameraFrame f;
    f.eye = view.eye;
    f.forward = view.forward;
    f.right = view.right;
    f.up = view.up;
    f.width = f.height = view.resolution;
    DepthOut out;
    out.depth = depth;
    out.ortho = view.orthographic;
    out.range = view.range;
    if (view.orthographic) {
        f.tan_half_x = f.tan_half_y = 1.0;  // unused
        const OrthoProjection o{view.scale, view.range};
        const AlphaCutout cutout(scene, f, view.scale);  // the holes seen along the light
        run_pipeline<BandBinner>(scene, f, options.threads, stats,
                                 options.coverage ? options.coverage : &cutout, &out, &o);
    } else {
        // pixel = (x/z)·scale + R/2: the frame's tan_half = (R/2)/scale.
        f.tan_half_x = f.tan_half_y = 0.5 * view.resolution / view.scale;
        const AlphaCutout cutout(scene, f);  // the map sees the holes the camera sees
        run_pipeline<BandBinner>(scene, f, options.threads, stats,
                                 options.coverage ? options.coverage : &cutout, &out, nullptr);
    }
    if (!out.written)  // nothing to rasterize (no triangles, or all at the eye)
        std::fill(depth, depth + static_cast<std::size_t>(view.resolution) * view.resolution,
                  kDepthEmpty);
}

}  // namespace

std::vector<float> rasterize_depth(const Scene& scene, const DepthView& view,
                                   const RasterOptions& options, RasterStats* stats) {
    std::vector<float> depth(static_cast<std::size_t>(view.resolution) * view.resolution);
    depth_pass(scene, view, depth.data(), options, stats);
    return depth;
}

void rasterize_depth_into(const Scene& scene, const DepthView& view, float* depth,
                          const RasterOptions& options, RasterStats* stats) {
    depth_pass(scene, view, depth, options, stats);
}

std::vector<std::uint32_t> coverage_count(const Scene& scene, const CameraFrame& frame,
                                          const RasterOptions& options) {
    return run_pipeline<CountBinner>(scene, frame, options.threads, nullptr);
}

std::vector<std::uint32_t> coverage_count(const Scene& scene, const RasterOptions& options) {
    return coverage_count(scene, make_camera_frame(scene.camera), options);
}

}  // namespace clshade
