// clshade — SPEC §3.7's light culling, on the host: for every shade work-item (CLS_W consecutive
// points of a band), the list of a light type's records that can reach one of its points.
//
// The cluster is the work-item itself: its points' world-space bounding box, from the resolved
// P planes (docs/design.md, "Light culling", says why and what else was measured). A light is
// dropped from a work-item's list only when its bounding sphere — LightBounds (loaders/lights/)
// widened by a margin far above the kernel's float rounding — misses that box, so every dropped
// light contributes exactly 0 to each of the work-item's points, and lists keep the records'
// order: the culled image is the same bits as the brute-force one.
//
//   LightGrid        one light type's spheres in a hierarchical world-space grid (camera
//                    independent: built when the lights are uploaded, reused by every band, frame
//                    and pass), and the order in which the device stores that type's records
//   build_culled_lists   per band: each work-item's box, its grid cells, the spheres that meet it
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "loaders/lights/light.h"

namespace clshade {

// A record's reach as the culler tests it.
struct CullSphere {
    enum Kind : std::uint8_t {
        Bounded,     // contributes 0 outside the sphere (x, y, z, r)
        Everywhere,  // no finite bound: in every list
        Nowhere      // contributes 0 everywhere (I = 0): in no list
    };
    float x = 0, y = 0, z = 0, r = 0;
    Kind kind = Everywhere;
};

// LightBounds widened for the kernel's float arithmetic: the radius by 0.2% plus 1e-5 of the
// sphere's distance from the origin (P, P_L and d each carry ~1e-7 relative rounding; a spot
// light's cone bound is off by well under 0.1% of its range for a 1e-4 rad error in cosθ).
CullSphere cull_sphere(const LightBounds& b);

// Does the sphere meet the box [lo, hi]? (Touching counts.)
bool sphere_meets_box(const CullSphere& s, const float lo[3], const float hi[3]);

// A hierarchical ("loose") grid: level l has cells of size cell_size() · 2^l, and a sphere is
// stored once, in the cell of its centre at the lowest level whose cell is at least its radius
// (a level that would hold under 1/32 of the spheres hands them to the next); a query visits, at
// each level, the cells of the box grown by that level's largest radius. So no sphere is seen
// twice by one query and none needs a duplicate check, whatever the spread of radii.
//
// The grid also chooses the order in which the device stores the records (order()): every
// Everywhere record first, then the Bounded ones level by level, cell by cell (in the cells'
// row-major order), in record order within a cell, then the Nowhere ones. Queries and lists
// speak of positions in that order. A query visits a level's cells in that same order, so what
// it finds comes out increasing without a sort, and the lights of neighbouring cells lie side
// by side in memory. The brute-force loops visit the same device records in the same order,
// so a culled sum is still the brute-force sum, bit for bit.
class LightGrid {
public:
    // cell_size <= 0: chosen from the spheres (their smallest radius, grown until the base
    // level has at most 2^20 cells).
    explicit LightGrid(std::vector<CullSphere> spheres, double cell_size = 0);

    size_t size() const { return order_.size(); }
    bool any_bounded() const { return bounded_ > 0; }
    double cell_size() const { return cell_; }  // the base level's
    size_t levels() const { return levels_.size(); }

    // order()[k]: the index, among the spheres given, of the record stored at position k.
    const std::vector<std::uint32_t>& order() const { return order_; }

    // Appends to `out`, in increasing order, the positions of every Everywhere record and of
    // every Bounded record whose sphere meets [lo, hi].
    void query(const float lo[3], const float hi[3], std::vector<std::uint32_t>& out) const;

    struct Entry {
        float x, y, z, rr;  // centre and squared radius (+inf: everywhere, -1: nowhere)
    };
    // The sphere of the record at position k, as query tests it.
    Entry entry(size_t k) const { return {x_[k], y_[k], z_[k], rr_[k]}; }

private:
    struct Level {
        double cell = 1;   // its cells' size
        double reach = 0;  // its largest radius
        int dims[3] = {1, 1, 1};
        std::vector<std::uint32_t> cell_start;  // dims product + 1 positions (absolute)
    };
    int cell_of(const Level& L, int a, double c) const;

    std::vector<std::uint32_t> order_;
    std::vector<float> x_, y_, z_, rr_;  // by position, padded by a block that meets nothing
    std::uint32_t everywhere_ = 0;       // positions [0, everywhere_)
    size_t bounded_ = 0;
    double cell_ = 1;
    double origin_[3] = {0, 0, 0};  // the smallest centre, every level's cell (0, 0, 0) corner
    std::vector<Level> levels_;
};

// One light type's lists for one band.
struct CulledLists {
    std::vector<std::uint32_t> index;   // the lists (device positions), one work-item's after
                                        // the other (empty when they went to index_at)
    std::vector<std::uint32_t> ranges;  // (offset, count) a work-item: 2 uints each
    std::uint64_t visits = 0;           // Σ over points of their work-item's list length
    // Per-chunk lists and counts while building, kept between bands so their memory is reused.
    std::vector<std::vector<std::uint32_t>> chunk_lists;
    std::vector<std::uint64_t> chunk_visits;
};

// Lists for the `items` work-items of `lanes` consecutive points each: point i at (px[i], py[i],
// pz[i]); points from `count` on are padding (their work-items' boxes leave them out). `threads`
// as resolve_threads. The grid is queried once for a group of up to kGroupPoints consecutive
// points whose work-items share a `key` (the host passes each work-item's image row; null: one
// key), so that a group's box stays small; it holds every work-item's box of the group, so its
// list holds every work-item's list, and each work-item keeps the group's lights that meet its
// own box, in order. With `index_at`, the lists go to index_at(total entries), called once
// (also with 0), instead of out.index (the host writes them straight into the mapped device
// buffer).
constexpr size_t kGroupPoints = 64;
void build_culled_lists(const LightGrid& grid, const float* px, const float* py, const float* pz,
                        size_t count, size_t lanes, size_t items, CulledLists& out, int threads = 0,
                        const std::uint32_t* key = nullptr,
                        const std::function<std::uint32_t*(size_t)>& index_at = {});

// Whether the work-items' filter may take its AVX2 version (where the CPU has it; the default)
// or must take the SSE2 one; returns the previous setting. For tests: both give the same lists.
bool use_avx2_cull_filter(bool on);

}  // namespace clshade
