// clshade — environment light (SPEC §3.3): a latitude-longitude image whose every texel is a
// directional light; method "median-cut" replaces the map by K directional lights (Debevec
// 2005), an approximation that validate checks twice (SPEC §6). Interface: loaders/lights/light.h.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json_fwd.hpp>

#include "loaders/shadow.h"

namespace clshade {

class JsonReader;
struct EnvironmentMap;  // loaders/environment.h
struct MedianCutLight;  // loaders/lights/median_cut.h
struct LightBounds;
struct LightLoadContext;
struct PackedLights;
namespace reference {
struct SurfacePoint;
struct Shading;
}  // namespace reference

struct EnvironmentLight {
    static constexpr const char* kType = "environment";
    std::string image;  // resolved path
    float scale = 1.0f;
    float rotation_deg = 0.0f;          // about +Y
    int env_width = 0, env_height = 0;  // optional "resolution"; 0 = the image's own
    bool visible = false;               // camera rays that miss the geometry see the map
    std::string method = "exact";       // "exact" or "median-cut" (docs/environment.md)
    int median_cut_lights = 256;        // "median-cut": K
    ShadowSettings shadow;              // "median-cut" only: a small orthographic map a light

    static constexpr int kDefaultShadowResolution = 256, kMaxShadowResolution = 2048;
    // K × resolution² at most (256 MB of floats): the maps of all K lights.
    static constexpr long long kMaxShadowTexels = 1LL << 26;

    // Set by load_assets: the decoded (and reduced) map, and for "median-cut" its K lights —
    // data that the kernels' packing and the reference both read.
    std::shared_ptr<const EnvironmentMap> map;
    std::shared_ptr<const std::vector<MedianCutLight>> median_cut;

    // {"type": "environment", "image", "scale"? 1, "rotation_deg"? 0, "resolution"? [W, H],
    //  "visible"? false, "method"? "exact", "median_cut_lights"? 256,
    //  "shadows"?, "shadow_map"? (median-cut only)}
    static EnvironmentLight read(const JsonReader& r, const nlohmann::json& j,
                                 const std::string& at);
    // Decodes the image (through the cache when there is one) and runs the median cut.
    void load_assets(const LightLoadContext& ctx);
    bool approximated() const { return method != "exact"; }
    LightBounds bounds() const;
    void pack(PackedLights& out) const;
    double kernel_flops() const;  // host/gpu/: per lane, one evaluation
    glm::dvec3 reference_contribution(const reference::SurfacePoint& s,
                                      const reference::Shading& sh) const;
};

}  // namespace clshade
