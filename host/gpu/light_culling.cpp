#include "host/gpu/light_culling.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "common/parallel.h"

#if defined(__SSE2__) || defined(_M_X64)
#include <emmintrin.h>
#endif

namespace clshade {

CullSphere cull_sphere(const LightBounds& b) {
    CullSphere s;
    if (b.none) {
        s.kind = CullSphere::Nowhere;
        return s;
    }
    if (b.infinite || !std::isfinite(b.radius) || !std::isfinite(b.center.x) ||
        !std::isfinite(b.center.y) || !std::isfinite(b.center.z)) {
        s.kind = CullSphere::Everywhere;
        return s;
    }
    s.kind = CullSphere::Bounded;
    s.x = static_cast<float>(b.center.x);
    s.y = static_cast<float>(b.center.y);
    s.z = static_cast<float>(b.center.z);
    const double far =
        std::max({std::fabs(b.center.x), std::fabs(b.center.y), std::fabs(b.center.z)}) + b.radius;
    // The margin: far above float rounding, far below what changes a list.
    s.r = static_cast<float>(b.radius * 1.005 + 1e-5 * far + 1e-30);
    return s;
}

namespace {

// Squared distance from (x, y, z) to the box [lo, hi] (0 inside).
inline float box_distance2(float x, float y, float z, const float lo[3], const float hi[3]) {
    const float dx = std::max({lo[0] - x, 0.0f, x - hi[0]});
    const float dy = std::max({lo[1] - y, 0.0f, y - hi[1]});
    const float dz = std::max({lo[2] - z, 0.0f, z - hi[2]});
    return dx * dx + dy * dy + dz * dz;
}

}  // namespace

bool sphere_meets_box(const CullSphere& s, const float lo[3], const float hi[3]) {
    if (s.kind != CullSphere::Bounded) return s.kind == CullSphere::Everywhere;
    return box_distance2(s.x, s.y, s.z, lo, hi) <= s.r * s.r;
}

LightGrid::LightGrid(std::vector<CullSphere> spheres, double cell_size) {
    if (spheres.size() >= std::numeric_limits<std::uint32_t>::max())
        throw std::length_error("LightGrid: too many lights");
    double lo[3] = {std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
                    std::numeric_limits<double>::max()};
    double hi[3] = {-lo[0], -lo[1], -lo[2]};
    double r_min = std::numeric_limits<double>::max(), r_max = 0;
    std::vector<std::uint32_t> everywhere, nowhere;
    for (size_t i = 0; i < spheres.size(); ++i) {
        const CullSphere& s = spheres[i];
        if (s.kind == CullSphere::Everywhere) everywhere.push_back(static_cast<std::uint32_t>(i));
        if (s.kind == CullSphere::Nowhere) nowhere.push_back(static_cast<std::uint32_t>(i));
        if (s.kind != CullSphere::Bounded) continue;
        ++bounded_;
        r_min = std::min(r_min, double(s.r));
        r_max = std::max(r_max, double(s.r));
        const double c[3] = {s.x, s.y, s.z};
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], c[a]);
            hi[a] = std::max(hi[a], c[a]);
        }
    }
    everywhere_ = static_cast<std::uint32_t>(everywhere.size());
    order_ = std::move(everywhere);
    order_.reserve(spheres.size());
    auto finish = [&] {  // the Nowhere records last, then every position's sphere
        order_.insert(order_.end(), nowhere.begin(), nowhere.end());
        entry_.resize(order_.size());
        for (size_t k = 0; k < order_.size(); ++k) {
            const CullSphere& s = spheres[order_[k]];
            entry_[k] = {s.x, s.y, s.z,
                         s.kind == CullSphere::Bounded      ? s.r * s.r
                         : s.kind == CullSphere::Everywhere ? std::numeric_limits<float>::infinity()
                                                            : -1.0f};
        }
    };
    if (bounded_ == 0) {
        finish();
        return;
    }
    for (int a = 0; a < 3; ++a) origin_[a] = lo[a];
    // The base cell: the smallest radius (or the caller's), no finer than the centres' extent in
    // 2^20 cells.
    cell_ = cell_size > 0 ? cell_size : std::max(r_min, 1e-30);
    auto dims_for = [&](double cell, int a) {
        const double n = std::floor((hi[a] - lo[a]) / cell) + 1;
        return n < 1 << 20 ? std::max(1, static_cast<int>(n)) : 1 << 20;
    };
    for (;;) {
        const double cells = double(dims_for(cell_, 0)) * dims_for(cell_, 1) * dims_for(cell_, 2);
        if (cells <= double(1 << 20) && dims_for(cell_, 0) < 1 << 20 &&
            dims_for(cell_, 1) < 1 << 20 && dims_for(cell_, 2) < 1 << 20)
            break;
        cell_ *= 1.25;
    }
    // Levels up to the largest radius (at most 48: beyond, the top level's cell is the radius).
    size_t n_levels = 1;
    while (n_levels < 48 && cell_ * std::ldexp(1.0, int(n_levels) - 1) < r_max) ++n_levels;
    levels_.resize(n_levels);
    for (size_t l = 0; l < n_levels; ++l) {
        Level& L = levels_[l];
        L.cell = cell_ * std::ldexp(1.0, int(l));
        if (l + 1 == n_levels) L.cell = std::max(L.cell, r_max);
        for (int a = 0; a < 3; ++a) L.dims[a] = dims_for(L.cell, a);
    }
    auto level_of = [&](float r) {
        size_t l = 0;
        while (l + 1 < n_levels && levels_[l].cell < double(r)) ++l;
        return l;
    };
    auto flat = [&](const Level& L, const CullSphere& s) {
        const int x = cell_of(L, 0, s.x), y = cell_of(L, 1, s.y), z = cell_of(L, 2, s.z);
        return (size_t(z) * size_t(L.dims[1]) + size_t(y)) * size_t(L.dims[0]) + size_t(x);
    };
    // Counting sort by (level, cell), in record order within a cell: positions after the
    // Everywhere records, level after level.
    for (Level& L : levels_) L.cell_start.assign(size_t(L.dims[0]) * L.dims[1] * L.dims[2] + 1, 0);
    for (const CullSphere& s : spheres)
        if (s.kind == CullSphere::Bounded) {
            Level& L = levels_[level_of(s.r)];
            ++L.cell_start[flat(L, s) + 1];
        }
    std::vector<std::vector<std::uint32_t>> fill(n_levels);
    std::uint32_t base = everywhere_;
    for (size_t l = 0; l < n_levels; ++l) {
        Level& L = levels_[l];
        L.cell_start[0] = base;
        for (size_t c = 0; c + 1 < L.cell_start.size(); ++c) L.cell_start[c + 1] += L.cell_start[c];
        base = L.cell_start.back();
        fill[l].assign(L.cell_start.begin(), L.cell_start.end() - 1);
    }
    order_.resize(base);
    for (size_t i = 0; i < spheres.size(); ++i) {
        const CullSphere& s = spheres[i];
        if (s.kind != CullSphere::Bounded) continue;
        const size_t l = level_of(s.r);
        order_[fill[l][flat(levels_[l], s)]++] = static_cast<std::uint32_t>(i);
    }
    // Drop the levels nobody landed in (queries skip them anyway; this keeps them cheap).
    levels_.erase(
        std::remove_if(levels_.begin(), levels_.end(),
                       [](const Level& L) { return L.cell_start.front() == L.cell_start.back(); }),
        levels_.end());
    finish();
}

int LightGrid::cell_of(const Level& L, int a, double c) const {
    const double f = std::floor((c - origin_[a]) / L.cell);
    return static_cast<int>(std::clamp(f, 0.0, double(L.dims[a] - 1)));
}

void LightGrid::query(const float lo[3], const float hi[3], std::vector<std::uint32_t>& out) const {
    for (std::uint32_t k = 0; k < everywhere_; ++k) out.push_back(k);
    size_t n = out.size();
    for (const Level& L : levels_) {
        // A sphere of this level that meets the box has its centre within L.cell of it (its
        // radius is at most L.cell): the cells of the box grown by L.cell (and a rounding).
        int c0[3], c1[3];
        bool outside = false;
        for (int a = 0; a < 3; ++a) {
            const double grow = L.cell * 1.001;
            const double f0 = std::floor((double(lo[a]) - grow - origin_[a]) / L.cell);
            const double f1 = std::floor((double(hi[a]) + grow - origin_[a]) / L.cell);
            if (f1 < 0.0 || f0 > double(L.dims[a] - 1)) outside = true;
            c0[a] = static_cast<int>(std::clamp(f0, 0.0, double(L.dims[a] - 1)));
            c1[a] = static_cast<int>(std::clamp(f1, 0.0, double(L.dims[a] - 1)));
        }
        if (outside) continue;
        // Cells in row-major order, each row of cells one run of positions: what meets the box
        // comes out increasing.
        for (int z = c0[2]; z <= c1[2]; ++z)
            for (int y = c0[1]; y <= c1[1]; ++y) {
                const size_t row = (size_t(z) * L.dims[1] + y) * L.dims[0];
                const std::uint32_t b = L.cell_start[row + c0[0]];
                const std::uint32_t e = L.cell_start[row + c1[0] + 1];
                if (b == e) continue;
                out.resize(n + (e - b));  // at most every sphere of the run; kept without a branch
                std::uint32_t* dst = out.data();
                for (std::uint32_t k = b; k < e; ++k) {
                    const Entry& en = entry_[k];
                    dst[n] = k;
                    n += box_distance2(en.x, en.y, en.z, lo, hi) <= en.rr;
                }
                out.resize(n);
            }
    }
}

namespace {

// The box of points [p0, p1).
void box_of(const float* px, const float* py, const float* pz, size_t p0, size_t p1, float lo[3],
            float hi[3]) {
    lo[0] = hi[0] = px[p0];
    lo[1] = hi[1] = py[p0];
    lo[2] = hi[2] = pz[p0];
    for (size_t p = p0 + 1; p < p1; ++p) {
        lo[0] = std::min(lo[0], px[p]);
        hi[0] = std::max(hi[0], px[p]);
        lo[1] = std::min(lo[1], py[p]);
        hi[1] = std::max(hi[1], py[p]);
        lo[2] = std::min(lo[2], pz[p]);
        hi[2] = std::max(hi[2], pz[p]);
    }
}

// The spheres j < m that meet [lo, hi] (the arrays padded to a multiple of kBlock with spheres
// that meet nothing, dst with room for as many): their ids written to dst in order, their count
// returned. The test is sphere_meets_box's, in the same operations, kBlock spheres at a time.
constexpr size_t kBlock = 4;
size_t keep_meeting(const float* sx, const float* sy, const float* sz, const float* srr,
                    const std::uint32_t* id, size_t m, const float lo[3], const float hi[3],
                    std::uint32_t* dst) {
    size_t n = 0;
#if defined(__SSE2__) || defined(_M_X64)
    const __m128 lx = _mm_set1_ps(lo[0]), ly = _mm_set1_ps(lo[1]), lz = _mm_set1_ps(lo[2]);
    const __m128 hx = _mm_set1_ps(hi[0]), hy = _mm_set1_ps(hi[1]), hz = _mm_set1_ps(hi[2]);
    const __m128 zero = _mm_setzero_ps();
    for (size_t j = 0; j < m; j += kBlock) {
        const __m128 x = _mm_loadu_ps(sx + j), y = _mm_loadu_ps(sy + j), z = _mm_loadu_ps(sz + j);
        const __m128 dx = _mm_max_ps(_mm_max_ps(_mm_sub_ps(lx, x), _mm_sub_ps(x, hx)), zero);
        const __m128 dy = _mm_max_ps(_mm_max_ps(_mm_sub_ps(ly, y), _mm_sub_ps(y, hy)), zero);
        const __m128 dz = _mm_max_ps(_mm_max_ps(_mm_sub_ps(lz, z), _mm_sub_ps(z, hz)), zero);
        const __m128 d2 =
            _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)), _mm_mul_ps(dz, dz));
        const auto bits =
            static_cast<unsigned>(_mm_movemask_ps(_mm_cmple_ps(d2, _mm_loadu_ps(srr + j))));
        for (size_t l = 0; l < kBlock; ++l) {  // written always, kept where the bit is set
            dst[n] = id[j + l];
            n += (bits >> l) & 1u;
        }
    }
#else
    for (size_t j = 0; j < m; ++j) {
        const float dx = std::max(std::max(lo[0] - sx[j], sx[j] - hi[0]), 0.0f);
        const float dy = std::max(std::max(lo[1] - sy[j], sy[j] - hi[1]), 0.0f);
        const float dz = std::max(std::max(lo[2] - sz[j], sz[j] - hi[2]), 0.0f);
        dst[n] = id[j];
        n += dx * dx + dy * dy + dz * dz <= srr[j];
    }
#endif
    return n;
}

}  // namespace

void build_culled_lists(const LightGrid& grid, const float* px, const float* py, const float* pz,
                        size_t count, size_t lanes, size_t items, CulledLists& out, int threads,
                        const std::uint32_t* key,
                        const std::function<std::uint32_t*(size_t)>& index_at) {
    out.index.clear();
    out.ranges.assign(2 * items, 0);
    out.visits = 0;
    if (items == 0) return;
    const size_t group_items = std::max<size_t>(1, kGroupPoints / lanes);
    // Group g spans work-items [start[g], start[g + 1]).
    std::vector<size_t> start;
    for (size_t g = 0; g < items; ++g)
        if (start.empty() || g - start.back() >= group_items || (key && key[g] != key[g - 1]))
            start.push_back(g);
    const size_t groups = start.size();
    start.push_back(items);
    const int n_threads = std::max(1, std::min<int>(resolve_threads(threads), int(groups / 8 + 1)));
    // Contiguous runs of groups a chunk, chunks concatenated in order: the same lists for any
    // thread count.
    const size_t chunks = std::min(groups, size_t(n_threads) * 8);
    std::vector<std::vector<std::uint32_t>>& lists = out.chunk_lists;
    if (lists.size() < chunks) lists.resize(chunks);
    for (size_t ch = 0; ch < chunks; ++ch) lists[ch].clear();
    std::vector<std::uint64_t>& visits = out.chunk_visits;
    visits.assign(chunks, 0);
    parallel_run(n_threads, [&](int t) {
        std::vector<std::uint32_t> group_list;
        std::vector<float> gx, gy, gz, grr;  // the group's spheres, structure of arrays
        std::vector<float> item_box;         // lo xyz, hi xyz of each work-item of the group
        for (size_t ch = size_t(t); ch < chunks; ch += size_t(n_threads)) {
            const size_t q0 = groups * ch / chunks, q1 = groups * (ch + 1) / chunks;
            std::vector<std::uint32_t>& list = lists[ch];
            for (size_t q = q0; q < q1; ++q) {
                const size_t g0 = start[q], g1 = start[q + 1];
                // The work-items' boxes, and the group's as their union: one pass over the points.
                item_box.resize(6 * (g1 - g0));
                float glo[3], ghi[3];
                bool any_points = false;
                for (size_t g = g0; g < g1; ++g) {
                    const size_t p0 = g * lanes, p1 = std::min(count, p0 + lanes);
                    if (p0 >= p1) continue;  // all padding
                    float* b = &item_box[6 * (g - g0)];
                    box_of(px, py, pz, p0, p1, b, b + 3);
                    for (int a = 0; a < 3; ++a) {
                        glo[a] = any_points ? std::min(glo[a], b[a]) : b[a];
                        ghi[a] = any_points ? std::max(ghi[a], b[3 + a]) : b[3 + a];
                    }
                    any_points = true;
                }
                group_list.clear();
                if (any_points) grid.query(glo, ghi, group_list);
                const size_t m = group_list.size();
                // Padded to a multiple of kBlock with spheres that meet nothing.
                const size_t padded = (m + kBlock - 1) / kBlock * kBlock;
                gx.resize(padded), gy.resize(padded), gz.resize(padded), grr.resize(padded);
                group_list.resize(padded);
                for (size_t j = 0; j < m; ++j) {
                    const LightGrid::Entry& e = grid.entry(group_list[j]);
                    gx[j] = e.x, gy[j] = e.y, gz[j] = e.z, grr[j] = e.rr;
                }
                for (size_t j = m; j < padded; ++j) gx[j] = gy[j] = gz[j] = 0, grr[j] = -1;
                for (size_t g = g0; g < g1; ++g) {
                    out.ranges[2 * g] = static_cast<std::uint32_t>(list.size());  // rebased below
                    const size_t p0 = g * lanes, p1 = std::min(count, p0 + lanes);
                    if (p0 >= p1) continue;  // all padding: an empty list
                    const float* lo = &item_box[6 * (g - g0)];
                    const float* hi = lo + 3;
                    const size_t before = list.size();
                    list.resize(before + padded);  // room for every sphere of the group
                    const size_t n =
                        keep_meeting(gx.data(), gy.data(), gz.data(), grr.data(), group_list.data(),
                                     m, lo, hi, list.data() + before);
                    list.resize(before + n);
                    out.ranges[2 * g + 1] = static_cast<std::uint32_t>(n);
                    visits[ch] += std::uint64_t(n) * (p1 - p0);
                }
            }
        }
    });
    size_t total = 0;
    for (size_t ch = 0; ch < chunks; ++ch) total += lists[ch].size();
    if (total >= std::numeric_limits<std::uint32_t>::max())
        throw std::length_error("build_culled_lists: light lists too long for one band");
    // Each chunk's lists at its offset: the ranges rebased, the entries copied (in parallel:
    // at 100k lights a band's lists are ~10 MB).
    std::vector<size_t> at(chunks + 1, 0);
    for (size_t ch = 0; ch < chunks; ++ch) at[ch + 1] = at[ch] + lists[ch].size();
    std::uint32_t* dst = nullptr;
    if (index_at) {
        dst = index_at(total);
    } else {
        out.index.resize(total);
        dst = out.index.data();
    }
    parallel_run(n_threads, [&](int t) {
        for (size_t ch = size_t(t); ch < chunks; ch += size_t(n_threads)) {
            const size_t q0 = groups * ch / chunks, q1 = groups * (ch + 1) / chunks;
            const auto base = static_cast<std::uint32_t>(at[ch]);
            for (size_t g = start[q0]; g < start[q1]; ++g) out.ranges[2 * g] += base;
            if (!lists[ch].empty())
                std::memcpy(dst + at[ch], lists[ch].data(),
                            lists[ch].size() * sizeof(std::uint32_t));
        }
    });
    for (size_t ch = 0; ch < chunks; ++ch) out.visits += visits[ch];
}

}  // namespace clshade
