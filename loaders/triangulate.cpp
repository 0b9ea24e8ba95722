// clshade — ear-clipping triangulation (after Eberly, "Triangulation by Ear Clipping", 2002).
#include "loaders/triangulate.h"

#include <algorithm>
#include <cmath>

namespace clshade {

namespace {

using glm::dvec2;
using glm::dvec3;

double cross2(const dvec2& a, const dvec2& b, const dvec2& c) {  // (b - a) x (c - a)
    return (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
}

}  // namespace

std::vector<std::array<std::uint32_t, 3>> triangulate_polygon(const std::vector<dvec3>& polygon) {
    std::vector<std::array<std::uint32_t, 3>> out;
    const size_t n = polygon.size();
    if (n < 3) return out;
    if (n == 3) return {{0u, 1u, 2u}};

    auto fan = [&]() {
        out.clear();
        for (size_t i = 1; i + 1 < n; ++i)
            out.push_back({0u, static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(i + 1)});
        return out;
    };
    if (n > kMaxEarClipVertices) return fan();  // bounds the O(n^2) clipping on hostile input

    // Newell's normal picks the projection plane: drop its largest axis.
    dvec3 normal(0.0);
    for (size_t i = 0; i < n; ++i) {
        const dvec3& a = polygon[i];
        const dvec3& b = polygon[(i + 1) % n];
        normal.x += (a.y - b.y) * (a.z + b.z);
        normal.y += (a.z - b.z) * (a.x + b.x);
        normal.z += (a.x - b.x) * (a.y + b.y);
    }
    if (!std::isfinite(normal.x + normal.y + normal.z)) return fan();
    const dvec3 an = glm::abs(normal);
    const int drop = (an.x >= an.y && an.x >= an.z) ? 0 : (an.y >= an.z ? 1 : 2);
    const int ax = (drop + 1) % 3, ay = (drop + 2) % 3;
    std::vector<dvec2> p(n);
    dvec2 lo(INFINITY), hi(-INFINITY);
    for (size_t i = 0; i < n; ++i) {
        p[i] = dvec2(polygon[i][ax], polygon[i][ay]);
        lo = glm::min(lo, p[i]);
        hi = glm::max(hi, p[i]);
    }
    // Orientation of the projected polygon (shoelace): ears are the vertices that turn its way.
    double area2 = 0.0;
    for (size_t i = 0; i < n; ++i) area2 += p[i].x * p[(i + 1) % n].y - p[(i + 1) % n].x * p[i].y;
    if (area2 == 0.0 || !std::isfinite(area2)) return fan();  // no area to cover
    const double s = area2 > 0.0 ? 1.0 : -1.0;
    const double extent = glm::max(hi.x - lo.x, hi.y - lo.y);
    const double eps = 1e-12 * extent * extent;  // |cross| below this counts as collinear

    std::vector<std::uint32_t> ring(n);
    for (size_t i = 0; i < n; ++i) ring[i] = static_cast<std::uint32_t>(i);

    // Ear clipping costs about n^2 containment tests on a simple polygon, but up to n^3 on a
    // self-intersecting one. Past this budget what is left is fanned: never a hang on hostile
    // input.
    const double budget = std::min(64.0 * double(n) * double(n), 5e8);
    double work = 0.0;

    auto is_ear = [&](size_t k) {
        const size_t m = ring.size();
        const std::uint32_t a = ring[(k + m - 1) % m], b = ring[k], c = ring[(k + 1) % m];
        if (s * cross2(p[a], p[b], p[c]) <= eps) return false;  // reflex or collinear
        work += static_cast<double>(m);
        for (size_t j = 0; j < m; ++j) {
            const std::uint32_t q = ring[j];
            if (q == a || q == b || q == c) continue;
            if (p[q] == p[a] || p[q] == p[b] || p[q] == p[c]) continue;  // a repeated vertex
            if (s * cross2(p[a], p[b], p[q]) >= 0.0 && s * cross2(p[b], p[c], p[q]) >= 0.0 &&
                s * cross2(p[c], p[a], p[q]) >= 0.0)
                return false;  // another vertex inside or on the candidate ear
        }
        return true;
    };

    size_t k = 0;
    while (ring.size() > 3) {
        const size_t m = ring.size();
        if (work > budget) {
            for (size_t j = 1; j + 1 < m; ++j) out.push_back({ring[0], ring[j], ring[j + 1]});
            return out;
        }
        bool clipped = false;
        // Drop collinear vertices first: they add no area.
        for (size_t step = 0; step < m && !clipped; ++step) {
            const size_t j = (k + step) % m;
            const std::uint32_t a = ring[(j + m - 1) % m], b = ring[j], c = ring[(j + 1) % m];
            if (std::abs(cross2(p[a], p[b], p[c])) <= eps) {
                ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(j));
                k = j % ring.size();
                clipped = true;
            }
        }
        if (clipped) continue;
        for (size_t step = 0; step < m && !clipped; ++step) {
            const size_t j = (k + step) % m;
            if (!is_ear(j)) continue;
            out.push_back({ring[(j + m - 1) % m], ring[j], ring[(j + 1) % m]});
            ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(j));
            k = j % ring.size();
            clipped = true;
        }
        if (!clipped) {
            // No ear: the polygon self-intersects. Clip the most convex vertex so we always finish.
            size_t best = 0;
            double best_cross = -INFINITY;
            for (size_t j = 0; j < m; ++j) {
                double c = s * cross2(p[ring[(j + m - 1) % m]], p[ring[j]], p[ring[(j + 1) % m]]);
                if (c > best_cross) {
                    best_cross = c;
                    best = j;
                }
            }
            out.push_back({ring[(best + m - 1) % m], ring[best], ring[(best + 1) % m]});
            ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(best));
            k = best % ring.size();
        }
    }
    if (std::abs(cross2(p[ring[0]], p[ring[1]], p[ring[2]])) > eps || out.empty())
        out.push_back({ring[0], ring[1], ring[2]});
    return out;
}

}  // namespace clshade
