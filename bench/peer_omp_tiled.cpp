// clshade-bench — the tiled many-light peer (see peer_omp_tiled.h). Compiled like peer_omp.cpp:
// -O3 -march=native -ffast-math (bench/CMakeLists.txt).
#include "bench/peer_omp_tiled.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <omp.h>
#include <xmmintrin.h>

#include "kernels/clshade_types.h"

namespace clshade::bench {

namespace {

constexpr int kTile = 16;

struct Rect {
    int x0 = 1, x1 = 0, y0 = 1, y1 = 0;  // tiles, inclusive; empty when x0 > x1
};

struct ViewSphere {
    float x, y, z, r;  // view space: right, up, forward; r < 0: everywhere
};

double now_ms() {
    return std::chrono::duration<double, std::milli>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
}

}  // namespace

void peer_omp_tiled_shade(const float* g, const unsigned char* covered, const PeerCamera& cam,
                          const PeerLights& L, const std::vector<PeerSphere>& point_spheres,
                          const std::vector<PeerSphere>& spot_spheres, float* out,
                          PeerTiledStats* stats, int threads) {
    const int W = cam.width, H = cam.height;
    const size_t stride = size_t(W) * H;
    const int tx_n = (W + kTile - 1) / kTile, ty_n = (H + kTile - 1) / kTile;
    const int np = int(point_spheres.size()), nl = np + int(spot_spheres.size());
    if (threads <= 0) threads = omp_get_num_procs();
    const double t0 = now_ms();

    // 1. Every light's sphere in view space and its screen rectangle in tiles.
    std::vector<ViewSphere> vs(nl);
    std::vector<Rect> rect(nl);
#pragma omp parallel for num_threads(threads) schedule(static)
    for (int i = 0; i < nl; ++i) {
        const PeerSphere& s = i < np ? point_spheres[i] : spot_spheres[i - np];
        const float v[3] = {s.x - cam.eye[0], s.y - cam.eye[1], s.z - cam.eye[2]};
        ViewSphere& o = vs[i];
        o.x = v[0] * cam.right[0] + v[1] * cam.right[1] + v[2] * cam.right[2];
        o.y = v[0] * cam.up[0] + v[1] * cam.up[1] + v[2] * cam.up[2];
        o.z = v[0] * cam.forward[0] + v[1] * cam.forward[1] + v[2] * cam.forward[2];
        o.r = s.r;
        Rect& r = rect[i];
        if (s.r < 0 || o.z - s.r <= 1e-3f * std::max(1.0f, s.r)) {
            if (s.r >= 0 && o.z + s.r < 0) continue;  // wholly behind the eye: no tile
            r = {0, tx_n - 1, 0, ty_n - 1};           // reaches the eye plane: every tile
            continue;
        }
        const float zn = o.z - s.r, zf = o.z + s.r;
        const float sx0 = std::min((o.x - s.r) / zn, (o.x - s.r) / zf);
        const float sx1 = std::max((o.x + s.r) / zn, (o.x + s.r) / zf);
        const float sy0 = std::min((o.y - s.r) / zn, (o.y - s.r) / zf);
        const float sy1 = std::max((o.y + s.r) / zn, (o.y + s.r) / zf);
        const float px0 = (sx0 / cam.tan_half_x + 1) * 0.5f * W;
        const float px1 = (sx1 / cam.tan_half_x + 1) * 0.5f * W;
        const float py0 = (1 - sy1 / cam.tan_half_y) * 0.5f * H;  // top
        const float py1 = (1 - sy0 / cam.tan_half_y) * 0.5f * H;
        if (px1 < 0 || px0 > W || py1 < 0 || py0 > H) continue;  // off screen
        r.x0 = std::clamp(int(std::floor(px0)) / kTile, 0, tx_n - 1);
        r.x1 = std::clamp(int(std::floor(px1)) / kTile, 0, tx_n - 1);
        r.y0 = std::clamp(int(std::floor(py0)) / kTile, 0, ty_n - 1);
        r.y1 = std::clamp(int(std::floor(py1)) / kTile, 0, ty_n - 1);
    }

    // 2. Bins of tile rows, then each tile's list: the row's lights whose rectangle covers the
    // tile and whose sphere meets the tile's frustum between its min and max depth.
    std::vector<std::vector<int>> row_bin(ty_n);
#pragma omp parallel for num_threads(threads) schedule(dynamic, 1)
    for (int ty = 0; ty < ty_n; ++ty)
        for (int i = 0; i < nl; ++i)
            if (rect[i].x0 <= rect[i].x1 && rect[i].y0 <= ty && ty <= rect[i].y1)
                row_bin[ty].push_back(i);
    const int tiles = tx_n * ty_n;
    std::vector<std::vector<int>> tile_list(tiles);
    std::vector<int> tile_pixels(tiles, 0);
#pragma omp parallel for num_threads(threads) schedule(dynamic, 4)
    for (int t = 0; t < tiles; ++t) {
        const int tx = t % tx_n, ty = t / tx_n;
        const int x0 = tx * kTile, x1 = std::min(W, x0 + kTile);
        const int y0 = ty * kTile, y1 = std::min(H, y0 + kTile);
        float zmin = INFINITY, zmax = -INFINITY;
        int n = 0;
        for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x) {
                const size_t p = size_t(y) * W + x;
                if (!covered[p]) continue;
                ++n;
                const float v[3] = {g[CLS_PLANE_PX * stride + p] - cam.eye[0],
                                    g[CLS_PLANE_PY * stride + p] - cam.eye[1],
                                    g[CLS_PLANE_PZ * stride + p] - cam.eye[2]};
                const float z =
                    v[0] * cam.forward[0] + v[1] * cam.forward[1] + v[2] * cam.forward[2];
                zmin = std::min(zmin, z);
                zmax = std::max(zmax, z);
            }
        tile_pixels[t] = n;
        if (n == 0) continue;
        // The tile's side planes through the eye, as slopes x/z and y/z of its edges.
        const float a0 = (2.0f * x0 / W - 1) * cam.tan_half_x;
        const float a1 = (2.0f * x1 / W - 1) * cam.tan_half_x;
        const float b0 = (1 - 2.0f * y1 / H) * cam.tan_half_y;  // bottom
        const float b1 = (1 - 2.0f * y0 / H) * cam.tan_half_y;  // top
        const float na0 = 1 / std::sqrt(1 + a0 * a0), na1 = 1 / std::sqrt(1 + a1 * a1);
        const float nb0 = 1 / std::sqrt(1 + b0 * b0), nb1 = 1 / std::sqrt(1 + b1 * b1);
        std::vector<int>& list = tile_list[t];
        for (const int i : row_bin[ty]) {
            if (tx < rect[i].x0 || tx > rect[i].x1) continue;
            const ViewSphere& s = vs[i];
            if (s.r >= 0) {
                if (s.z + s.r < zmin || s.z - s.r > zmax) continue;
                if ((s.x - a0 * s.z) * na0 < -s.r || (a1 * s.z - s.x) * na1 < -s.r ||
                    (s.y - b0 * s.z) * nb0 < -s.r || (b1 * s.z - s.y) * nb1 < -s.r)
                    continue;
            }
            list.push_back(i);
        }
    }
    const double t1 = now_ms();

    // 3. Each tile's covered pixels over its lights, with peer_omp's SIMD loops.
    double visits = 0;
#pragma omp parallel num_threads(threads) reduction(+ : visits)
    {
        const unsigned saved_csr = _mm_getcsr();
        _mm_setcsr(saved_csr | 0x8040);  // FTZ | DAZ
        constexpr size_t kStride = size_t(kTile) * kTile;
        std::vector<float> tg(size_t(CLS_PLANE_COUNT) * kStride, 0.0f), to(3 * kStride);
        std::vector<size_t> pix(kStride);
        PeerLights tl;
        tl.dx = L.dx, tl.dy = L.dy, tl.dz = L.dz, tl.dr = L.dr, tl.dg = L.dg, tl.db = L.db;
        tl.phong = L.phong;
        static const int kPlanes[] = {
            CLS_PLANE_PX,  CLS_PLANE_PY,    CLS_PLANE_PZ,    CLS_PLANE_NX,    CLS_PLANE_NY,
            CLS_PLANE_NZ,  CLS_PLANE_VX,    CLS_PLANE_VY,    CLS_PLANE_VZ,    CLS_PLANE_KDR,
            CLS_PLANE_KDG, CLS_PLANE_KDB,   CLS_PLANE_KSR,   CLS_PLANE_KSG,   CLS_PLANE_KSB,
            CLS_PLANE_NS,  CLS_PLANE_BASER, CLS_PLANE_BASEG, CLS_PLANE_BASEB, CLS_PLANE_UNLIT};
#pragma omp for schedule(dynamic, 4)
        for (int t = 0; t < tiles; ++t) {
            if (tile_pixels[t] == 0) continue;
            const int tx = t % tx_n, ty = t / tx_n;
            const int x0 = tx * kTile, x1 = std::min(W, x0 + kTile);
            const int y0 = ty * kTile, y1 = std::min(H, y0 + kTile);
            size_t n = 0;
            for (int y = y0; y < y1; ++y)
                for (int x = x0; x < x1; ++x)
                    if (covered[size_t(y) * W + x]) pix[n++] = size_t(y) * W + x;
            for (const int p : kPlanes)
                for (size_t k = 0; k < n; ++k) tg[size_t(p) * kStride + k] = g[p * stride + pix[k]];
            tl.px.clear(), tl.py.clear(), tl.pz.clear(), tl.p_inv_range.clear();
            tl.pr.clear(), tl.pg.clear(), tl.pb.clear();
            tl.sx.clear(), tl.sy.clear(), tl.sz.clear(), tl.s_inv_range.clear();
            tl.sr.clear(), tl.sg.clear(), tl.sb.clear(), tl.sdx.clear(), tl.sdy.clear();
            tl.sdz.clear(), tl.s_cos_total.clear(), tl.s_inv_band.clear();
            for (const int i : tile_list[t]) {
                if (i < np) {
                    tl.px.push_back(L.px[i]), tl.py.push_back(L.py[i]), tl.pz.push_back(L.pz[i]);
                    tl.p_inv_range.push_back(L.p_inv_range[i]);
                    tl.pr.push_back(L.pr[i]), tl.pg.push_back(L.pg[i]), tl.pb.push_back(L.pb[i]);
                } else {
                    const int j = i - np;
                    tl.sx.push_back(L.sx[j]), tl.sy.push_back(L.sy[j]), tl.sz.push_back(L.sz[j]);
                    tl.s_inv_range.push_back(L.s_inv_range[j]);
                    tl.sr.push_back(L.sr[j]), tl.sg.push_back(L.sg[j]), tl.sb.push_back(L.sb[j]);
                    tl.sdx.push_back(L.sdx[j]), tl.sdy.push_back(L.sdy[j]);
                    tl.sdz.push_back(L.sdz[j]), tl.s_cos_total.push_back(L.s_cos_total[j]);
                    tl.s_inv_band.push_back(L.s_inv_band[j]);
                }
            }
            visits += double(n) * double(tile_list[t].size());
            peer_omp_shade(tg.data(), kStride, n, tl, to.data(), 1, false);
            for (size_t k = 0; k < n; ++k)
                for (int c = 0; c < 3; ++c) out[c * stride + pix[k]] = to[c * kStride + k];
        }
        _mm_setcsr(saved_csr);
    }
    if (stats) {
        stats->cull_ms = t1 - t0;
        stats->shade_ms = now_ms() - t1;
        stats->light_visits = visits;
    }
}

}  // namespace clshade::bench
