// clshade — polygon triangulation for OBJ faces with more than three vertices.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

namespace clshade {

// Triangulates a simple polygon (convex or concave, planar or nearly so) by ear clipping in the
// plane its Newell normal is most aligned with. Returns triangles as indices into `polygon`, each
// wound like the polygon, so the set covers the polygon's area exactly with no triangle outside.
// Collinear vertices are dropped rather than turned into zero-area triangles. Degenerate or
// self-intersecting input never hangs or fails: it falls back to clipping whatever is left (and a
// polygon of more than kMaxEarClipVertices vertices, or one that exhausts the work budget of the
// .cpp, is fanned).
// Why not tinyobjloader's triangulation: 2.0.0rc10 splits every quad along its shorter diagonal,
// which puts a triangle outside a concave quad (a dart whose reflex vertex lies far from the
// shorter diagonal).
constexpr size_t kMaxEarClipVertices = 16384;
std::vector<std::array<std::uint32_t, 3>> triangulate_polygon(
    const std::vector<glm::dvec3>& polygon);

}  // namespace clshade
