#include "loaders/lights/point.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "loaders/json_reader.h"
#include "loaders/lights/light.h"

namespace clshade {

PointLight PointLight::read(const JsonReader& r, const nlohmann::json& j, const std::string& at) {
    r.only_keys(j, at, {"type", "position", "intensity", "range", "shadows", "shadow_map"});
    PointLight l;
    l.position = glm::vec3(r.vec3(r.required(j, at, "position"), key_path(at, "position")));
    l.intensity = glm::vec3(r.colour(r.required(j, at, "intensity"), key_path(at, "intensity")));
    if (const auto* g = JsonReader::optional(j, "range"))
        l.range = static_cast<float>(r.positive(*g, key_path(at, "range")));
    l.shadow = read_shadow_settings(r, j, at, kDefaultShadowResolution, kMaxShadowResolution);
    return l;
}

// With a range the window is 0 from d = range on (SPEC §3.2): a sphere. I = 0: nowhere.
LightBounds PointLight::bounds() const {
    LightBounds b;
    if (intensity.x == 0 && intensity.y == 0 && intensity.z == 0) {
        b.infinite = false;
        b.none = true;
        return b;
    }
    if (range > 0) {
        b.infinite = false;
        b.center = glm::dvec3(position);
        b.radius = range;
    }
    return b;
}

}  // namespace clshade
