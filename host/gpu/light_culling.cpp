#include "host/gpu/light_culling.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "common/parallel.h"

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

LightGrid::LightGrid(std::vector<CullSphere> spheres, double cell_size)
    : spheres_(std::move(spheres)) {
    if (spheres_.size() >= std::numeric_limits<std::uint32_t>::max())
        throw std::length_error("LightGrid: too many lights");
    by_record_.resize(spheres_.size());
    for (size_t i = 0; i < spheres_.size(); ++i) {
        const CullSphere& s = spheres_[i];
        by_record_[i] = {s.x, s.y, s.z,
                         s.kind == CullSphere::Bounded      ? s.r * s.r
                         : s.kind == CullSphere::Everywhere ? std::numeric_limits<float>::infinity()
                                                            : -1.0f};
    }
    double lo[3] = {std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
                    std::numeric_limits<double>::max()};
    double hi[3] = {-lo[0], -lo[1], -lo[2]};
    std::vector<float> radii;
    for (size_t i = 0; i < spheres_.size(); ++i) {
        const CullSphere& s = spheres_[i];
        if (s.kind == CullSphere::Everywhere) everywhere_.push_back(static_cast<std::uint32_t>(i));
        if (s.kind != CullSphere::Bounded) continue;
        ++bounded_;
        radii.push_back(s.r);
        const double c[3] = {s.x, s.y, s.z};
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], c[a] - s.r);
            hi[a] = std::max(hi[a], c[a] + s.r);
        }
    }
    if (bounded_ == 0) return;
    std::nth_element(radii.begin(), radii.begin() + radii.size() / 2, radii.end());
    cell_ = cell_size > 0 ? cell_size : std::max<double>(radii[radii.size() / 2], 1e-30);
    const double extent =
        std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], std::numeric_limits<double>::min()});
    // At most 256 cells an axis and 2^24 list entries.
    cell_ = std::max(cell_, extent / 256.0);
    auto dims_for = [&](double cell, int a) {
        return std::max(1, static_cast<int>(std::ceil((hi[a] - lo[a]) / cell)));
    };
    auto cells_of = [&](double cell, const CullSphere& s, int a, int& c0, int& c1) {
        const double c[3] = {s.x, s.y, s.z};
        const int n = dims_for(cell, a);
        c0 = std::clamp(static_cast<int>(std::floor((c[a] - s.r - lo[a]) / cell)), 0, n - 1);
        c1 = std::clamp(static_cast<int>(std::floor((c[a] + s.r - lo[a]) / cell)), 0, n - 1);
    };
    for (;;) {
        size_t total = 0;
        for (const CullSphere& s : spheres_) {
            if (s.kind != CullSphere::Bounded) continue;
            size_t n = 1;
            for (int a = 0; a < 3; ++a) {
                int c0, c1;
                cells_of(cell_, s, a, c0, c1);
                n *= size_t(c1 - c0 + 1);
            }
            total += n;
        }
        if (total <= (size_t(1) << 24)) break;
        cell_ *= 1.25;
    }
    for (int a = 0; a < 3; ++a) {
        origin_[a] = static_cast<float>(lo[a]);
        dims_[a] = dims_for(cell_, a);
    }
    // The origin as a float may sit above lo by a rounding: cells_of clamps, and query clamps
    // the same way, so a sphere is always listed in the cells a box near it looks in.
    const size_t cells = size_t(dims_[0]) * dims_[1] * dims_[2];
    std::vector<std::uint32_t> count(cells + 1, 0);
    auto for_cells = [&](const CullSphere& s, auto&& fn) {
        int c0[3], c1[3];  // dims_ <= 256: each fits 8 bits
        for (int a = 0; a < 3; ++a) {
            const double c[3] = {s.x, s.y, s.z};
            c0[a] = std::clamp(static_cast<int>(std::floor((c[a] - s.r - origin_[a]) / cell_)), 0,
                               dims_[a] - 1);
            c1[a] = std::clamp(static_cast<int>(std::floor((c[a] + s.r - origin_[a]) / cell_)), 0,
                               dims_[a] - 1);
        }
        const std::uint32_t first =
            std::uint32_t(c0[0]) | std::uint32_t(c0[1]) << 8 | std::uint32_t(c0[2]) << 16;
        for (int z = c0[2]; z <= c1[2]; ++z)
            for (int y = c0[1]; y <= c1[1]; ++y)
                for (int x = c0[0]; x <= c1[0]; ++x)
                    fn((size_t(z) * dims_[1] + y) * dims_[0] + x, first);
    };
    for (const CullSphere& s : spheres_)
        if (s.kind == CullSphere::Bounded)
            for_cells(s, [&](size_t c, std::uint32_t) { ++count[c + 1]; });
    for (size_t c = 0; c < cells; ++c) count[c + 1] += count[c];
    cell_start_ = count;
    entry_.resize(count[cells]);
    entry_id_.resize(count[cells]);
    entry_first_cell_.resize(count[cells]);
    std::vector<std::uint32_t> fill(count.begin(), count.end() - 1);
    for (size_t i = 0; i < spheres_.size(); ++i) {
        const CullSphere& s = spheres_[i];
        if (s.kind != CullSphere::Bounded) continue;
        for_cells(s, [&](size_t c, std::uint32_t first) {
            const std::uint32_t k = fill[c]++;
            entry_[k] = {s.x, s.y, s.z, s.r * s.r};
            entry_id_[k] = static_cast<std::uint32_t>(i);
            entry_first_cell_[k] = first;
        });
    }
}

void LightGrid::query(const float lo[3], const float hi[3], std::vector<std::uint32_t>& out,
                      std::vector<std::uint32_t>& scratch) const {
    const size_t first = out.size();
    if (bounded_ == 0) {
        out.insert(out.end(), everywhere_.begin(), everywhere_.end());
        return;
    }
    int c0[3], c1[3];
    bool outside = false;
    for (int a = 0; a < 3; ++a) {
        const double f0 = std::floor((double(lo[a]) - origin_[a]) / cell_);
        const double f1 = std::floor((double(hi[a]) - origin_[a]) / cell_);
        // A box beyond the grid on either side meets only the edge cells' spheres, if any.
        if (f1 < -1.0 || f0 > double(dims_[a])) outside = true;
        c0[a] = static_cast<int>(std::clamp(f0, 0.0, double(dims_[a] - 1)));
        c1[a] = static_cast<int>(std::clamp(f1, 0.0, double(dims_[a] - 1)));
    }
    size_t cells_visited = 0;
    if (!outside) {
        for (int z = c0[2]; z <= c1[2]; ++z)
            for (int y = c0[1]; y <= c1[1]; ++y)
                for (int x = c0[0]; x <= c1[0]; ++x) {
                    const size_t c = (size_t(z) * dims_[1] + y) * dims_[0] + x;
                    const std::uint32_t b = cell_start_[c], e = cell_start_[c + 1];
                    if (b == e) continue;
                    ++cells_visited;
                    for (std::uint32_t k = b; k < e; ++k) {
                        // A sphere is listed in every cell it touches: report it only from the
                        // first visited cell of its own (per axis the later of its first cell
                        // and the query's), so each appears once.
                        const std::uint32_t f = entry_first_cell_[k];
                        if (std::max(int(f & 255), c0[0]) != x ||
                            std::max(int(f >> 8 & 255), c0[1]) != y ||
                            std::max(int(f >> 16), c0[2]) != z)
                            continue;
                        const Entry& en = entry_[k];
                        if (box_distance2(en.x, en.y, en.z, lo, hi) <= en.rr)
                            out.push_back(entry_id_[k]);
                    }
                }
    }
    // Each cell's list is increasing; several cells' together are not: sort. Then merge the
    // Everywhere records in.
    if (cells_visited > 1) std::sort(out.begin() + first, out.end());
    if (!everywhere_.empty()) {
        scratch.assign(out.begin() + first, out.end());
        out.resize(first);
        std::merge(scratch.begin(), scratch.end(), everywhere_.begin(), everywhere_.end(),
                   std::back_inserter(out));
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

}  // namespace

void build_culled_lists(const LightGrid& grid, const float* px, const float* py, const float* pz,
                        size_t count, size_t lanes, size_t items, CulledLists& out, int threads,
                        const std::uint32_t* key) {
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
    std::vector<std::vector<std::uint32_t>> lists(chunks);
    std::vector<std::uint64_t> visits(chunks, 0);
    parallel_run(n_threads, [&](int t) {
        std::vector<std::uint32_t> group_list, scratch;
        std::vector<float> gx, gy, gz, grr;  // the group's spheres, structure of arrays
        for (size_t ch = size_t(t); ch < chunks; ch += size_t(n_threads)) {
            const size_t q0 = groups * ch / chunks, q1 = groups * (ch + 1) / chunks;
            std::vector<std::uint32_t>& list = lists[ch];
            for (size_t q = q0; q < q1; ++q) {
                const size_t g0 = start[q], g1 = start[q + 1];
                const size_t gp0 = g0 * lanes, gp1 = std::min(count, g1 * lanes);
                group_list.clear();
                if (gp0 < gp1) {
                    float lo[3], hi[3];
                    box_of(px, py, pz, gp0, gp1, lo, hi);
                    grid.query(lo, hi, group_list, scratch);
                }
                const size_t m = group_list.size();
                gx.resize(m), gy.resize(m), gz.resize(m), grr.resize(m);
                for (size_t j = 0; j < m; ++j) {
                    const LightGrid::Entry& e = grid.entry(group_list[j]);
                    gx[j] = e.x, gy[j] = e.y, gz[j] = e.z, grr[j] = e.rr;
                }
                for (size_t g = g0; g < g1; ++g) {
                    out.ranges[2 * g] = static_cast<std::uint32_t>(list.size());  // rebased below
                    const size_t p0 = g * lanes, p1 = std::min(count, p0 + lanes);
                    if (p0 >= p1) continue;  // all padding: an empty list
                    float lo[3], hi[3];
                    box_of(px, py, pz, p0, p1, lo, hi);
                    const size_t before = list.size();
                    list.resize(before + m);  // at most every sphere of the group
                    std::uint32_t* dst = list.data() + before;
                    size_t n = 0;
                    for (size_t j = 0; j < m; ++j) {
                        const float dx = std::max(std::max(lo[0] - gx[j], gx[j] - hi[0]), 0.0f);
                        const float dy = std::max(std::max(lo[1] - gy[j], gy[j] - hi[1]), 0.0f);
                        const float dz = std::max(std::max(lo[2] - gz[j], gz[j] - hi[2]), 0.0f);
                        dst[n] = group_list[j];
                        n += dx * dx + dy * dy + dz * dz <= grr[j] ? 1 : 0;
                    }
                    list.resize(before + n);
                    out.ranges[2 * g + 1] = static_cast<std::uint32_t>(n);
                    visits[ch] += std::uint64_t(n) * (p1 - p0);
                }
            }
        }
    });
    size_t total = 0;
    for (const auto& l : lists) total += l.size();
    if (total >= std::numeric_limits<std::uint32_t>::max())
        throw std::length_error("build_culled_lists: light lists too long for one band");
    out.index.reserve(total);
    for (size_t ch = 0; ch < chunks; ++ch) {
        const size_t q0 = groups * ch / chunks, q1 = groups * (ch + 1) / chunks;
        const size_t g0 = start[q0], g1 = start[q1];
        const auto base = static_cast<std::uint32_t>(out.index.size());
        for (size_t g = g0; g < g1; ++g) out.ranges[2 * g] += base;
        out.index.insert(out.index.end(), lists[ch].begin(), lists[ch].end());
        out.visits += visits[ch];
    }
}

}  // namespace clshade
