// clshade — spot light (SPEC §3.2): a point light times pbrt-v3's SpotLight::Falloff of
// cosθ = (−vL)·normalize(D). Interface: loaders/lights/light.h.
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

struct SpotLight {
    static constexpr const char* kType = "spot";
    glm::vec3 position{0.0f};
    glm::vec3 direction{0, -1, 0};  // where the spot points, unit
    glm::vec3 intensity{0.0f};
    float total_width_deg = 30.0f;    // half-angle of the cone (pbrt's totalWidth)
    float falloff_start_deg = 20.0f;  // half-angle where the falloff begins
    float range = 0.0f;               // > 0: the glTF range window; 0: none
    ShadowSettings shadow;            // a perspective map, or a cube map for a wide cone

    static constexpr int kDefaultShadowResolution = 2048, kMaxShadowResolution = 8192;
    // Cones wider than this (total_width_deg) are shadowed by a cube map, as a point light is,
    // whose faces are at most PointLight::kMaxShadowResolution.
    static constexpr double kMaxPerspectiveShadowDeg = 75.0;
    bool cube_shadow() const { return total_width_deg > kMaxPerspectiveShadowDeg; }

    // {"type": "spot", "position", "direction", "intensity", "total_width_deg"? 30,
    //  "falloff_start_deg"? 20, "range"?, "shadows"?, "shadow_map"?}, 0 < falloff_start ≤
    //  total_width < 180
    static SpotLight read(const JsonReader& r, const nlohmann::json& j, const std::string& at);
    void load_assets(const LightLoadContext&) {}
    LightBounds bounds() const;
    void pack(PackedLights& out) const;
    double kernel_flops() const;  // host/gpu/: per lane, one evaluation
    glm::dvec3 reference_contribution(const reference::SurfacePoint& s,
                                      const reference::Shading& sh) const;
};

}  // namespace clshade
