// clshade — Wavefront OBJ meshes, flattened into the world-space Scene.
#pragma once

#include <string>

#include <glm/glm.hpp>

#include "loaders/scene.h"

namespace clshade {

// Appends one OBJ file (and the MTL libraries it names) to `scene` in world space: positions are
// transformed by `transform`, normals by the inverse transpose of its upper 3x3 (then normalised).
// Its materials are appended to scene.materials (materials[0] stays the SPEC §3.1 default and is
// added if the scene has none yet); faces without `usemtl`, or naming a material no MTL defines,
// use material 0. Polygons are triangulated by ear clipping in their dominant plane (concave ones
// correctly). A face without `vn` is flat: Triangle::normal[0] == Triangle::kNoNormal.
// Updates scene.bounds (over the vertices that faces use), scene.warnings and scene.mesh_count.
// Returns the number of triangles added.
// Throws InputError(obj_path, "line N", ...) for malformed input (bad, zero or out-of-range
// indices, NaN/inf numbers, binary content), InputError(obj_path, "", ...) for a missing file or
// an OBJ without faces, and InputError(mtl_path, "line N", ...) for a malformed MTL.
size_t load_obj_into(Scene& scene, const std::string& obj_path, const glm::dmat4& transform);

}  // namespace clshade
