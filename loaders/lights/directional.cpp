#include "loaders/lights/directional.h"

#include <nlohmann/json.hpp>

#include "loaders/json_reader.h"
#include "loaders/lights/light.h"

namespace clshade {

DirectionalLight DirectionalLight::read(const JsonReader& r, const nlohmann::json& j,
                                        const std::string& at) {
    r.only_keys(j, at, {"type", "direction", "radiance", "shadows", "shadow_map"});
    DirectionalLight l;
    l.direction = glm::vec3(
        glm::normalize(r.direction(r.required(j, at, "direction"), key_path(at, "direction"))));
    l.radiance = glm::vec3(r.colour(r.required(j, at, "radiance"), key_path(at, "radiance")));
    l.shadow = read_shadow_settings(r, j, at, kDefaultShadowResolution, kMaxShadowResolution);
    return l;
}

LightBounds DirectionalLight::bounds() const { return {}; }  // everywhere

}  // namespace clshade
