// clshade — what every Scene a loader returns must satisfy (loaders/scene.h), checked by the
// fuzz targets on whatever they load: indices in range, finite geometry, the default material.
#pragma once

#include <cmath>
#include <cstring>
#include <string>

#include "fuzz/fuzz_util.h"
#include "loaders/scene.h"

namespace clshade::fuzz {

inline bool finite(const glm::vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
inline bool non_negative(const glm::vec3& v) { return v.x >= 0 && v.y >= 0 && v.z >= 0; }

// The promises of mtl_loader.h for one material: finite, non-negative colours, d in [0, 1].
inline void check_material(const Material& m, const std::string& who) {
    check(finite(m.Ka) && finite(m.Kd) && finite(m.Ks) && finite(m.Ke) && std::isfinite(m.Ns) &&
              std::isfinite(m.d),
          who + ": material \"" + m.name + "\" has a non-finite value");
    check(non_negative(m.Ka) && non_negative(m.Kd) && non_negative(m.Ks) && non_negative(m.Ke),
          who + ": material \"" + m.name + "\" has a negative colour");
    check(m.d >= 0 && m.d <= 1, who + ": material \"" + m.name + "\" has d outside [0, 1]");
}

inline void check_scene(const Scene& s, const std::string& who) {
    check(!s.materials.empty(), who + ": a scene without materials[0]");
    for (const Material& m : s.materials) check_material(m, who);
    for (const glm::vec3& p : s.positions) check(finite(p), who + ": a non-finite position");
    for (const glm::vec3& n : s.normals)
        check(finite(n) && std::abs(glm::length(n) - 1.0f) < 1e-3f,
              who + ": a normal that is not finite and of length 1");
    for (const Triangle& t : s.triangles) {
        for (int k = 0; k < 3; ++k) check(t.vertex[k] < s.positions.size(), who + ": vertex index");
        if (t.normal[0] != Triangle::kNoNormal)
            for (int k = 0; k < 3; ++k)
                check(t.normal[k] < s.normals.size(), who + ": normal index out of range");
        check(t.material < s.materials.size(), who + ": material index out of range");
    }
    if (!s.triangles.empty()) {
        check(!s.bounds.empty && finite(s.bounds.min) && finite(s.bounds.max),
              who + ": bounds of a scene with triangles");
        for (const Triangle& t : s.triangles)
            for (int k = 0; k < 3; ++k) {
                const glm::vec3& p = s.positions[t.vertex[k]];
                check(glm::all(glm::greaterThanEqual(p, s.bounds.min)) &&
                          glm::all(glm::lessThanEqual(p, s.bounds.max)),
                      who + ": a vertex outside the bounds");
            }
    }
}

template <typename T>
bool same_bits(const T& a, const T& b) {
    return std::memcmp(&a, &b, sizeof(T)) == 0;
}

}  // namespace clshade::fuzz
