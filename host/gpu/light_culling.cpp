#include "host/gpu/light_culling.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "common/parallel.h"

#if defined(__SSE2__) || defined(_M_X64)
#include <emmintrin.h>
#endif
#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#define CLSHADE_CULL_AVX2 1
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

// Four spheres (structure of arrays, from x[0], y[0], …) against the box [lo, hi]: bit l set
// where sphere l meets it. The test is box_distance2's, in the same operations.
constexpr size_t kBlock = 4;
#if defined(__SSE2__) || defined(_M_X64)
struct Box4 {
    __m128 lx, ly, lz, hx, hy, hz;
    Box4(const float lo[3], const float hi[3])
        : lx(_mm_set1_ps(lo[0])),
          ly(_mm_set1_ps(lo[1])),
          lz(_mm_set1_ps(lo[2])),
          hx(_mm_set1_ps(hi[0])),
          hy(_mm_set1_ps(hi[1])),
          hz(_mm_set1_ps(hi[2])) {}
};
inline unsigned meets4(const Box4& b, const float* x, const float* y, const float* z,
                       const float* rr) {
    const __m128 zero = _mm_setzero_ps();
    const __m128 px = _mm_loadu_ps(x), py = _mm_loadu_ps(y), pz = _mm_loadu_ps(z);
    const __m128 dx = _mm_max_ps(_mm_max_ps(_mm_sub_ps(b.lx, px), _mm_sub_ps(px, b.hx)), zero);
    const __m128 dy = _mm_max_ps(_mm_max_ps(_mm_sub_ps(b.ly, py), _mm_sub_ps(py, b.hy)), zero);
    const __m128 dz = _mm_max_ps(_mm_max_ps(_mm_sub_ps(b.lz, pz), _mm_sub_ps(pz, b.hz)), zero);
    const __m128 d2 =
        _mm_add_ps(_mm_add_ps(_mm_mul_ps(dx, dx), _mm_mul_ps(dy, dy)), _mm_mul_ps(dz, dz));
    return static_cast<unsigned>(_mm_movemask_ps(_mm_cmple_ps(d2, _mm_loadu_ps(rr))));
}
#else
struct Box4 {
    float lo[3], hi[3];
    Box4(const float l[3], const float h[3]) : lo{l[0], l[1], l[2]}, hi{h[0], h[1], h[2]} {}
};
inline unsigned meets4(const Box4& b, const float* x, const float* y, const float* z,
                       const float* rr) {
    unsigned bits = 0;
    for (size_t l = 0; l < kBlock; ++l)
        bits |= unsigned(box_distance2(x[l], y[l], z[l], b.lo, b.hi) <= rr[l]) << l;
    return bits;
}
#endif

// Appends id(j) for each set bit j < kBlock of `bits` at dst[n], in order, without a branch
// (dst has room for kBlock more); returns the new n.
template <class Id>
inline size_t append_bits(unsigned bits, std::uint32_t* dst, size_t n, Id id) {
    for (size_t l = 0; l < kBlock; ++l) {
        dst[n] = id(l);
        n += (bits >> l) & 1u;
    }
    return n;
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
        // Padded by a block of spheres that meet nothing (a query's last block reads past).
        const size_t n = order_.size();
        x_.assign(n + kBlock, 0.0f), y_.assign(n + kBlock, 0.0f), z_.assign(n + kBlock, 0.0f);
        rr_.assign(n + kBlock, -1.0f);
        for (size_t k = 0; k < n; ++k) {
            const CullSphere& s = spheres[order_[k]];
            x_[k] = s.x, y_[k] = s.y, z_[k] = s.z;
            rr_[k] = s.kind == CullSphere::Bounded      ? s.r * s.r
                     : s.kind == CullSphere::Everywhere ? std::numeric_limits<float>::infinity()
                                                        : -1.0f;
        }
    };
    if (bounded_ == 0) {
        finish();
        return;
    }
    for (int a = 0; a < 3; ++a) origin_[a] = lo[a];
    // Level l holds the spheres of radius in (R·2^(l−1), R·2^l], R = the smallest radius (or the
    // caller's), in cells of R·2^l, no finer than the centres' extent in 2^20 cells. (Cells of
    // half that hug a query's grown box more tightly: the 100k example's queries scanned 116
    // spheres each instead of 143, but in 8.8 runs instead of 5.6, and took the same time.)
    cell_ = cell_size > 0 ? cell_size : std::max(r_min, 1e-30);
    auto dims_for = [&](double cell, int a) {
        const double n = std::floor((hi[a] - lo[a]) / cell) + 1;
        return n < 1 << 20 ? std::max(1, static_cast<int>(n)) : 1 << 20;
    };
    double finest = cell_;
    for (;;) {
        const double cells =
            double(dims_for(finest, 0)) * dims_for(finest, 1) * dims_for(finest, 2);
        if (cells <= double(1 << 20) && dims_for(finest, 0) < 1 << 20 &&
            dims_for(finest, 1) < 1 << 20 && dims_for(finest, 2) < 1 << 20)
            break;
        finest *= 1.25;
    }
    // Levels up to the largest radius (at most 48: beyond, the top level's bound is the radius).
    size_t n_levels = 1;
    while (n_levels < 48 && cell_ * std::ldexp(1.0, int(n_levels) - 1) < r_max) ++n_levels;
    std::vector<double> bound(n_levels);
    levels_.resize(n_levels);
    for (size_t l = 0; l < n_levels; ++l) {
        bound[l] = cell_ * std::ldexp(1.0, int(l));
        if (l + 1 == n_levels) bound[l] = std::max(bound[l], r_max);
        Level& L = levels_[l];
        L.cell = std::max(bound[l], finest);
        for (int a = 0; a < 3; ++a) L.dims[a] = dims_for(L.cell, a);
    }
    auto bound_level = [&](float r) {
        size_t l = 0;
        while (l + 1 < n_levels && bound[l] < double(r)) ++l;
        return l;
    };
    // Each level's spheres and largest radius (how far its query grows the box). A level that
    // would hold under 1/32 of the spheres moves them up to the next (whose cells are larger
    // still: always allowed): each level a query visits costs its cells' lookups whatever it
    // holds, and R is the smallest radius, so level 0 is often one sphere (the many-light
    // examples' lights span radii of exactly a factor 2).
    std::vector<size_t> members(n_levels, 0);
    for (const CullSphere& s : spheres)
        if (s.kind == CullSphere::Bounded) {
            const size_t l = bound_level(s.r);
            ++members[l];
            levels_[l].reach = std::max(levels_[l].reach, double(s.r));
        }
    for (size_t l = 0; l + 1 < n_levels; ++l)
        if (members[l] * 32 < bounded_) {
            members[l + 1] += members[l];
            members[l] = 0;
            levels_[l + 1].reach = std::max(levels_[l + 1].reach, levels_[l].reach);
        }
    // A sphere's level: the first from its bound's that kept its members.
    std::vector<size_t> target(n_levels);
    for (size_t l = n_levels; l-- > 0;)
        target[l] = members[l] > 0 || l + 1 == n_levels ? l : target[l + 1];
    auto level_of = [&](float r) { return target[bound_level(r)]; };
    auto flat = [&](const Level& L, const CullSphere& s) {
        const int x = cell_of(L, 0, s.x), y = cell_of(L, 1, s.y), z = cell_of(L, 2, s.z);
        return (size_t(z) * size_t(L.dims[1]) + size_t(y)) * size_t(L.dims[0]) + size_t(x);
    };
    // Levels nobody lands in get no cells.
    // Counting sort by (level, cell), in record order within a cell: positions after the
    // Everywhere records, level after level.
    for (size_t l = 0; l < n_levels; ++l) {
        Level& L = levels_[l];
        L.cell_start.assign(members[l] ? size_t(L.dims[0]) * L.dims[1] * L.dims[2] + 1 : 1, 0);
    }
    for (const CullSphere& s : spheres)
        if (s.kind == CullSphere::Bounded) {
            Level& L = levels_[level_of(s.r)];
            ++L.cell_start[flat(L, s) + 1];
        }
    std::vector<std::vector<std::uint32_t>> fill(n_levels);
    std::uint32_t base = everywhere_;
    for (size_t l = 0; l < n_levels; ++l) {
        Level& L = levels_[l];
        if (members[l] == 0) continue;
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
    levels_.erase(std::remove_if(levels_.begin(), levels_.end(),
                                 [](const Level& L) { return L.cell_start.size() < 2; }),
                  levels_.end());
    finish();
}

int LightGrid::cell_of(const Level& L, int a, double c) const {
    const double f = std::floor((c - origin_[a]) / L.cell);
    return static_cast<int>(std::clamp(f, 0.0, double(L.dims[a] - 1)));
}

void LightGrid::query(const float lo[3], const float hi[3], std::vector<std::uint32_t>& out) const {
    size_t n = out.size();
    // `out` is kept larger than what it holds (n) while the runs are scanned: each run's
    // blocks write without a branch, and it grows geometrically.
    auto room = [&](size_t more) {
        if (out.size() < n + more) out.resize(std::max(2 * out.size(), n + more + 64));
    };
    room(everywhere_);
    for (std::uint32_t k = 0; k < everywhere_; ++k) out[n++] = k;
    const Box4 box(lo, hi);
    for (const Level& L : levels_) {
        // A sphere of this level that meets the box has its centre within L.reach of it: the
        // cells of the box grown by L.reach (and a rounding).
        int c0[3], c1[3];
        bool outside = false;
        for (int a = 0; a < 3; ++a) {
            const double grow = L.reach * 1.001;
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
                room(e - b + kBlock);
                std::uint32_t* dst = out.data();
                for (std::uint32_t k = b; k < e; k += kBlock) {
                    unsigned bits = meets4(box, &x_[k], &y_[k], &z_[k], &rr_[k]);
                    if (e - k < kBlock) bits &= (1u << (e - k)) - 1;  // the run's last block
                    n = append_bits(bits, dst, n, [k](size_t l) { return k + std::uint32_t(l); });
                }
            }
    }
    out.resize(n);
}

namespace {

// The box of points [p0, p1) (p1 > p0), four at a time where SSE2 is there. A NaN coordinate
// is passed over (min and max keep what they had), so it cannot void a box.
void box_of(const float* px, const float* py, const float* pz, size_t p0, size_t p1, float lo[3],
            float hi[3]) {
    const float* const axis[3] = {px, py, pz};
    for (int a = 0; a < 3; ++a) {
        const float* v = axis[a];
        float l = std::numeric_limits<float>::infinity(), h = -l;
        size_t p = p0;
#if defined(__SSE2__) || defined(_M_X64)
        if (p1 - p0 >= 4) {
            // _mm_min_ps(x, acc) is (x < acc ? x : acc), as std::min(acc, x): acc where x is NaN.
            __m128 vl = _mm_set1_ps(l), vh = _mm_set1_ps(h);
            for (; p + 4 <= p1; p += 4) {
                const __m128 x = _mm_loadu_ps(v + p);
                vl = _mm_min_ps(x, vl);
                vh = _mm_max_ps(x, vh);
            }
            alignas(16) float ls[4], hs[4];
            _mm_store_ps(ls, vl);
            _mm_store_ps(hs, vh);
            for (int k = 0; k < 4; ++k) l = std::min(l, ls[k]), h = std::max(h, hs[k]);
        }
#endif
        for (; p < p1; ++p) l = std::min(l, v[p]), h = std::max(h, v[p]);
        lo[a] = l;
        hi[a] = h;
    }
}

// One work-item's filter: the group's spheres j < m (the arrays padded to a multiple of
// kFilterBlock with spheres that meet nothing; dst with room for as many) that meet [lo, hi],
// their ids written to dst in order; returns their count. Two versions of the same test: SSE2,
// and AVX2 where the CPU has it (eight spheres a step; no FMA, so the same bits).
constexpr size_t kFilterBlock = 8;
using FilterFn = size_t (*)(const float*, const float*, const float*, const float*,
                            const std::uint32_t*, size_t, const float*, const float*,
                            std::uint32_t*);

size_t filter_blocks_of_4(const float* gx, const float* gy, const float* gz, const float* grr,
                          const std::uint32_t* ids, size_t m, const float* lo, const float* hi,
                          std::uint32_t* dst) {
    const Box4 box(lo, hi);
    size_t n = 0;
    for (size_t j = 0; j < m; j += kBlock)
        n = append_bits(meets4(box, gx + j, gy + j, gz + j, grr + j), dst, n,
                        [ids, j](size_t l) { return ids[j + l]; });
    return n;
}

#ifdef CLSHADE_CULL_AVX2
// For each 8-bit mask, the positions of its set bits in order, a nibble each (lowest first):
// the permutation that packs the kept lanes to the front.
struct PackTable {
    std::uint32_t nibbles[256];
    PackTable() {
        for (unsigned m = 0; m < 256; ++m) {
            std::uint32_t v = 0;
            unsigned k = 0;
            for (unsigned l = 0; l < 8; ++l)
                if (m >> l & 1u) v |= l << (4 * k++);
            nibbles[m] = v;
        }
    }
};
const PackTable kPack;

__attribute__((target("avx2,popcnt"))) size_t filter_blocks_of_8(const float* gx, const float* gy,
                                                                 const float* gz, const float* grr,
                                                                 const std::uint32_t* ids, size_t m,
                                                                 const float* lo, const float* hi,
                                                                 std::uint32_t* dst) {
    const __m256 lx = _mm256_set1_ps(lo[0]), ly = _mm256_set1_ps(lo[1]), lz = _mm256_set1_ps(lo[2]);
    const __m256 hx = _mm256_set1_ps(hi[0]), hy = _mm256_set1_ps(hi[1]), hz = _mm256_set1_ps(hi[2]);
    const __m256 zero = _mm256_setzero_ps();
    const __m256i shifts = _mm256_setr_epi32(0, 4, 8, 12, 16, 20, 24, 28);
    const __m256i nibble = _mm256_set1_epi32(0xf);
    size_t n = 0;
    for (size_t j = 0; j < m; j += 8) {
        const __m256 x = _mm256_loadu_ps(gx + j), y = _mm256_loadu_ps(gy + j),
                     z = _mm256_loadu_ps(gz + j);
        const __m256 dx =
            _mm256_max_ps(_mm256_max_ps(_mm256_sub_ps(lx, x), _mm256_sub_ps(x, hx)), zero);
        const __m256 dy =
            _mm256_max_ps(_mm256_max_ps(_mm256_sub_ps(ly, y), _mm256_sub_ps(y, hy)), zero);
        const __m256 dz =
            _mm256_max_ps(_mm256_max_ps(_mm256_sub_ps(lz, z), _mm256_sub_ps(z, hz)), zero);
        const __m256 d2 = _mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(dx, dx), _mm256_mul_ps(dy, dy)),
                                        _mm256_mul_ps(dz, dz));
        const auto bits = static_cast<unsigned>(
            _mm256_movemask_ps(_mm256_cmp_ps(d2, _mm256_loadu_ps(grr + j), _CMP_LE_OQ)));
        // The kept ids packed to the front of eight lanes, all eight written, n advanced by how
        // many were kept.
        const __m256i order = _mm256_and_si256(
            _mm256_srlv_epi32(_mm256_set1_epi32(int(kPack.nibbles[bits])), shifts), nibble);
        const __m256i packed = _mm256_permutevar8x32_epi32(
            _mm256_loadu_si256(reinterpret_cast<const __m256i*>(ids + j)), order);
        _mm256_storeu_si256(reinterpret_cast<__m256i*>(dst + n), packed);
        n += size_t(__builtin_popcount(bits));
    }
    return n;
}
#endif

bool avx2_filter_available() {
#ifdef CLSHADE_CULL_AVX2
    return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("popcnt");
#else
    return false;
#endif
}

std::atomic<bool> g_avx2_filter{avx2_filter_available()};

}  // namespace

bool use_avx2_cull_filter(bool on) {
    const bool was = g_avx2_filter.load();
    g_avx2_filter.store(on && avx2_filter_available());
    return was;
}

void build_culled_lists(const LightGrid& grid, const float* px, const float* py, const float* pz,
                        size_t count, size_t lanes, size_t items, CulledLists& out, int threads,
                        const std::uint32_t* key,
                        const std::function<std::uint32_t*(size_t)>& index_at) {
    out.index.clear();
    out.ranges.assign(2 * items, 0);
    out.visits = 0;
    if (items == 0) {
        if (index_at) index_at(0);
        return;
    }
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
#ifdef CLSHADE_CULL_AVX2
    const FilterFn filter = g_avx2_filter.load() ? filter_blocks_of_8 : filter_blocks_of_4;
#else
    const FilterFn filter = filter_blocks_of_4;
#endif
    parallel_run(n_threads, [&](int t) {
        std::vector<std::uint32_t> group_list;
        std::vector<float> gx, gy, gz, grr;  // the group's spheres, structure of arrays
        std::vector<float> item_box;         // lo xyz, hi xyz of each work-item of the group
        for (size_t ch = size_t(t); ch < chunks; ch += size_t(n_threads)) {
            const size_t q0 = groups * ch / chunks, q1 = groups * (ch + 1) / chunks;
            // The chunk's list and count on this thread's stack while it is built: the chunks'
            // vectors and counts sit side by side, and writing them from two cores would share
            // their cache lines (measured: a fifth of the 1k example's culling time).
            std::vector<std::uint32_t> list;
            list.swap(lists[ch]);
            std::uint64_t chunk_visits = 0;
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
                // Padded to a multiple of kFilterBlock with spheres that meet nothing.
                const size_t padded = (m + kFilterBlock - 1) / kFilterBlock * kFilterBlock;
                gx.resize(padded), gy.resize(padded), gz.resize(padded), grr.resize(padded);
                group_list.resize(padded);
                for (size_t j = 0; j < m; ++j) {
                    const LightGrid::Entry e = grid.entry(group_list[j]);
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
                    // The group's spheres that meet the work-item's box, in order.
                    const size_t n = filter(gx.data(), gy.data(), gz.data(), grr.data(),
                                            group_list.data(), m, lo, hi, list.data() + before);
                    list.resize(before + n);
                    out.ranges[2 * g + 1] = static_cast<std::uint32_t>(n);
                    chunk_visits += std::uint64_t(n) * (p1 - p0);
                }
            }
            lists[ch].swap(list);
            visits[ch] = chunk_visits;
        }
    });
    size_t total = 0;
    for (size_t ch = 0; ch < chunks; ++ch) total += lists[ch].size();
    if (total >= std::numeric_limits<std::uint32_t>::max())
        throw std::length_error("build_culled_lists: light lists too long for one band");
    // Each chunk's lists at its offset: the ranges rebased, the entries copied — on this thread
    // unless they are many (a band's lists are a few MB at most at 100k lights, copied in well
    // under a millisecond, less than starting threads costs).
    std::vector<size_t> at(chunks + 1, 0);
    for (size_t ch = 0; ch < chunks; ++ch) at[ch + 1] = at[ch] + lists[ch].size();
    std::uint32_t* dst = nullptr;
    if (index_at) {
        dst = index_at(total);
    } else {
        out.index.resize(total);
        dst = out.index.data();
    }
    const int copy_threads = total >= (size_t(1) << 22) ? n_threads : 1;
    parallel_run(copy_threads, [&](int t) {
        for (size_t ch = size_t(t); ch < chunks; ch += size_t(copy_threads)) {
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
