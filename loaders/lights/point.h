// clshade — point light (SPEC §3.2): d = ‖P_L − P‖, vL = (P_L − P)/d, E = I/d², times the glTF
// range window when "range" is set. Interface: loaders/lights/light.h.
#pragma once

#include <string>

#include <glm/glm.hpp>
#include <nlohmann/json_fwd.hpp>

#include "loaders/shadow.h"

namespace clshade {

class JsonReader;
struct LightBounds;
struct LightLoadContext;
struct PackedLights;
namespace reference {
struct SurfacePoint;
struct Shading;
}  // namespace reference

struct PointLight {
    static constexpr const char* kType = "point";
    // A cube map: six faces of this resolution (6 × 4096² floats = 400 MB at most).
    static constexpr int kDefaultShadowResolution = 1024, kMaxShadowResolution = 4096;
    glm::vec3 position{0.0f};   // P_L, world space
    glm::vec3 intensity{0.0f};  // I (RGB)
    float range = 0.0f;         // > 0: the glTF range window; 0: none
    ShadowSettings shadow;      // "shadows", "shadow_map": a cube map (SPEC §3.5)

    // {"type": "point", "position": [x,y,z], "intensity": I, "range"?: r > 0,
    //  "shadows"?: false, "shadow_map"?: {...} (docs/shadows.md)}
    static PointLight read(const JsonReader& r, const nlohmann::json& j, const std::string& at);
    void load_assets(const LightLoadContext&) {}
    LightBounds bounds() const;          // loaders/
    void pack(PackedLights& out) const;  // host/gpu/
    double kernel_flops() const;         // host/gpu/: per lane, one evaluation
    glm::dvec3 reference_contribution(const reference::SurfacePoint& s,
                                      const reference::Shading& sh) const;  // reference/
};

}  // namespace clshade
