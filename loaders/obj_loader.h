// clshade — Wavefront OBJ meshes, flattened into the world-space Scene.
//
// Two steps, so a file several meshes or scenes name is read once (loaders/asset_cache.h):
//   parse_obj   reads the text, checks it, resolves materials and triangulates: everything that
//               does not depend on where the mesh is placed. The result is immutable and shareable.
//   append_obj  places one parsed file into a Scene with a transform.
// load_obj_into is exactly parse_obj + append_obj, so a cached and an uncached load run the same
// arithmetic on the same double-precision object-space values and give bit-identical scenes.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "loaders/mtl_loader.h"
#include "loaders/scene.h"

namespace clshade {

// One OBJ file as parsed, in object space and double precision (nothing is rounded to float
// until append_obj has transformed it).
struct ObjFile {
    static constexpr size_t kNone = static_cast<size_t>(-1);

    // A triangle of the file, after ear clipping, in the order append_obj emits them.
    struct Tri {
        size_t v[3];   // into positions
        size_t vn[3];  // into normals; kNone where the face has no `vn` (then flat is set)
        size_t vt[3] = {kNone, kNone, kNone};  // into texcoords; kNone where a corner has no `vt`
        size_t material;  // into materials; kNone: the scene's default material 0
        bool flat;        // some corner of the face has no `vn`
    };

    std::string path;                    // as the caller named it (messages use it)
    std::vector<glm::dvec3> positions;   // every `v`, as written (w and colours dropped)
    std::vector<size_t> position_lines;  // the line of each, for append_obj's errors
    std::vector<glm::dvec3> normals;     // every `vn`, as written (not normalised)
    std::vector<size_t> normal_lines;
    std::vector<glm::dvec2> texcoords;  // every `vt`: u, v as written (v = 0 if absent; w dropped)
    std::vector<Tri> triangles;
    std::vector<Material> materials;        // what its MTL libraries define (first one wins)
    std::vector<std::string> warnings;      // OBJ and MTL warnings, in file order, each once
    std::vector<std::string> dependencies;  // the other files the parse read or looked for
                                            // (MTL libraries, found or not): a cache must
                                            // re-parse when any of them changes
};

// How parse_obj reads an MTL library; empty: parse_mtl. (The asset cache passes its own.)
using MtlReader = std::function<std::shared_ptr<const MtlFile>(const std::string& path)>;

// Reads and checks one OBJ file. Faces without `usemtl`, or naming a material no MTL defines,
// use the default material. Polygons are triangulated by ear clipping in their dominant plane
// (concave ones correctly).
// Throws InputError(obj_path, "line N", ...) for malformed input (bad, zero or out-of-range
// indices, NaN/inf numbers, binary content), InputError(obj_path, "", ...) for a missing file or
// an OBJ without faces, and InputError(mtl_path, "line N", ...) for a malformed MTL.
ObjFile parse_obj(const std::string& obj_path, const MtlReader& read_mtl = {});

// Appends a parsed file to `scene` in world space: positions are transformed by `transform`,
// normals by the inverse transpose of its upper 3x3 (then normalised). Its materials are appended
// to scene.materials (materials[0] stays the SPEC §3.1 default and is added if the scene has none
// yet). A face without `vn` is flat: Triangle::normal[0] == Triangle::kNoNormal. Only vertices
// that faces use are appended. Updates scene.bounds (over those vertices), scene.warnings (the
// file's, each said once per scene) and scene.mesh_count. Returns the number of triangles added.
// All or nothing: on an InputError (a singular transform, a vertex outside the float range once
// transformed, every face degenerate, too many vertices) the scene is left as it was.
size_t append_obj(Scene& scene, const ObjFile& obj, const glm::dmat4& transform);

// parse_obj + append_obj.
size_t load_obj_into(Scene& scene, const std::string& obj_path, const glm::dmat4& transform);

}  // namespace clshade
