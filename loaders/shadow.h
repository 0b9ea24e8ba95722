// clshade — shadows (SPEC §3.5): a light's "shadows" and "shadow_map" settings, and the shadow-map
// data that the host rasterizes (host/raster/shadow_maps.h) and both the kernels' packing
// (host/gpu/shadows.cpp) and the reference's own lookup (reference/shadows.cpp) read.
//
// The lookup itself is documented once, exactly, in docs/shadows.md; the kernel
// (kernels/shadow.h) and the reference implement it apart.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json_fwd.hpp>

namespace clshade {

class JsonReader;

// A light's shadow settings: {"shadows": true, "shadow_map": {"resolution": 2048, "filter":
// "pcf", "radius": 1, "bias": 0.5, "slope_bias": 0.25, "normal_offset": 1.5}}; every bias is in
// texels of the map at the receiver (docs/shadows.md).
struct ShadowSettings {
    enum class Filter { Hard, Pcf };
    bool enabled = false;
    int resolution = 2048;  // texels a side (a cube map: a face)
    Filter filter = Filter::Pcf;
    int radius = 1;              // PCF tent radius, texels (1: 2x2 taps, bilinear)
    double bias = 0.5;           // constant depth bias
    double slope_bias = 0.25;    // depth bias × tan(angle between N and vL), tan clamped to 20
    double normal_offset = 1.5;  // the lookup point moves this far × sin(that angle) along N
    // The PCF radius the lookup uses: 0 for "hard".
    int lookup_radius() const { return filter == Filter::Hard ? 0 : radius; }
};

// Reads "shadows" and "shadow_map" of the light object `j` at `at` ("lights[2]"), with the
// light's default resolution and its largest allowed one (a cube map's faces are smaller).
ShadowSettings read_shadow_settings(const JsonReader& r, const nlohmann::json& j,
                                    const std::string& at, int default_resolution,
                                    int max_resolution);

// One depth image as a light sees the scene, rasterized at texel centres (docs/shadows.md).
// The frame is stored in float: kernels and reference read the same numbers.
struct ShadowMap {
    enum class Kind : int { Perspective = 0, Orthographic = 1, Cube = 2 };
    Kind kind = Kind::Perspective;
    glm::vec3 origin{0.0f};  // the light (perspective, cube) or the map plane's centre (ortho)
    glm::vec3 right{1, 0, 0}, up{0, 1, 0}, forward{0, 0, -1};  // unit; forward: the light's view
    float scale = 1.0f;  // texels per unit: of tangent (perspective, cube), of length (ortho)
    int resolution = 0;  // texels a side
    int faces = 1;       // 6 for a cube: +X, −X, +Y, −Y, +Z, −Z, each resolution²
    // The depth along the face's forward axis of the nearest surface on each texel centre's ray
    // (ortho: from origin's plane), row-major from the top-left, face after face; kEmpty where
    // nothing is hit.
    std::vector<float> depth;
    static constexpr float kEmpty = 3.402823466e38f;  // FLT_MAX: every receiver is in front
    // The lookup's parameters, from the light's ShadowSettings.
    int radius = 1;  // 0 = hard
    float bias = 0.5f, slope_bias = 0.25f, normal_offset = 1.5f;
};

// The maps of a scene: per scene light (index as in Scene::lights), its maps, one per shadowed
// light it packs into (a median-cut environment: one per median-cut light); empty = unshadowed.
struct ShadowMaps {
    std::vector<std::vector<ShadowMap>> per_light;
    double raster_ms = 0;  // rasterizing them all
    bool empty() const {
        for (const auto& v : per_light)
            if (!v.empty()) return false;
        return true;
    }
    const ShadowMap* find(size_t light, size_t sub) const {
        if (light >= per_light.size() || sub >= per_light[light].size()) return nullptr;
        return &per_light[light][sub];
    }
};

// The cube face axes (right, up, forward) of face f = 0..5 (+X, −X, +Y, −Y, +Z, −Z), so that
// the face's texel (i, j) looks along forward + ((i+0.5)/R·2−1)·right + (1−(j+0.5)/R·2)·up.
void cube_face_axes(int face, glm::vec3& right, glm::vec3& up, glm::vec3& forward);

}  // namespace clshade
