// clshade — directional light (SPEC §3.2): vL = −normalize(direction), E = radiance, the same at
// every surface point. Interface: loaders/lights/light.h.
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

struct DirectionalLight {
    static constexpr const char* kType = "directional";
    glm::vec3 direction{0, -1, 0};  // where the light travels, unit
    glm::vec3 radiance{0.0f};       // E (RGB)
    ShadowSettings shadow;          // an orthographic map fitted to the scene and the camera

    static constexpr int kDefaultShadowResolution = 2048, kMaxShadowResolution = 8192;

    // {"type": "directional", "direction": [x,y,z] ≠ 0, "radiance": E, "shadows"?, "shadow_map"?}
    static DirectionalLight read(const JsonReader& r, const nlohmann::json& j,
                                 const std::string& at);
    void load_assets(const LightLoadContext&) {}
    LightBounds bounds() const;
    void pack(PackedLights& out) const;
    double kernel_flops() const;  // host/gpu/: per lane, one evaluation
    glm::dvec3 reference_contribution(const reference::SurfacePoint& s,
                                      const reference::Shading& sh) const;
};

}  // namespace clshade
