#include "loaders/lights/spot.h"

#include <cmath>

#include <nlohmann/json.hpp>

#include "common/math.h"
#include "loaders/json_reader.h"
#include "loaders/lights/light.h"
#include "loaders/lights/point.h"

namespace clshade {

SpotLight SpotLight::read(const JsonReader& r, const nlohmann::json& j, const std::string& at) {
    r.only_keys(j, at,
                {"type", "position", "direction", "intensity", "total_width_deg",
                 "falloff_start_deg", "range", "shadows", "shadow_map"});
    SpotLight l;
    l.position = glm::vec3(r.vec3(r.required(j, at, "position"), key_path(at, "position")));
    l.direction = glm::vec3(
        glm::normalize(r.direction(r.required(j, at, "direction"), key_path(at, "direction"))));
    l.intensity = glm::vec3(r.colour(r.required(j, at, "intensity"), key_path(at, "intensity")));
    double total = l.total_width_deg, start = l.falloff_start_deg;
    if (const auto* t = JsonReader::optional(j, "total_width_deg"))
        total = r.number(*t, key_path(at, "total_width_deg"));
    if (const auto* f = JsonReader::optional(j, "falloff_start_deg"))
        start = r.number(*f, key_path(at, "falloff_start_deg"));
    if (!(total < 180.0))
        r.fail(key_path(at, "total_width_deg"), "must be < 180, got " + fmt_number(total));
    if (!(start > 0.0))
        r.fail(key_path(at, "falloff_start_deg"), "must be > 0, got " + fmt_number(start));
    if (!(start <= total))
        r.fail(key_path(at, "falloff_start_deg"),
               "must be <= total_width_deg (" + fmt_number(total) + "), got " + fmt_number(start));
    l.total_width_deg = static_cast<float>(total);
    l.falloff_start_deg = static_cast<float>(start);
    if (const auto* g = JsonReader::optional(j, "range"))
        l.range = static_cast<float>(r.positive(*g, key_path(at, "range")));
    l.shadow = read_shadow_settings(r, j, at, kDefaultShadowResolution, kMaxShadowResolution);
    if (l.cube_shadow() && l.shadow.resolution > PointLight::kMaxShadowResolution)
        r.fail(key_path(key_path(at, "shadow_map"), "resolution"),
               "a spot light wider than " + fmt_number(kMaxPerspectiveShadowDeg) +
                   " degrees is shadowed by a cube map, whose faces are at most " +
                   std::to_string(PointLight::kMaxShadowResolution) + ", got " +
                   std::to_string(l.shadow.resolution));
    return l;
}

// The cone of half-angle θ = total_width cut off at the range (a spherical sector), bounded by
// the smaller of two spheres: for θ ≤ 45° the sphere through the apex and the cap's rim
// (radius range / (2 cos θ), centred on the axis); for 45° < θ ≤ 90° the sphere around the rim's
// disc (centre apex + D·range·cos θ, radius range·sin θ); wider cones: the range sphere.
// I = 0: nowhere.
LightBounds SpotLight::bounds() const {
    LightBounds b;
    if (intensity.x == 0 && intensity.y == 0 && intensity.z == 0) {
        b.infinite = false;
        b.none = true;
        return b;
    }
    if (!(range > 0)) return b;
    b.infinite = false;
    const double theta = radians(total_width_deg), r = range;
    const glm::dvec3 apex(position), axis = glm::normalize(glm::dvec3(direction));
    if (theta <= kPi / 4) {
        b.radius = r / (2.0 * std::cos(theta));
        b.center = apex + axis * b.radius;
    } else if (theta <= kPi / 2) {
        b.radius = r * std::sin(theta);
        b.center = apex + axis * (r * std::cos(theta));
    } else {
        b.radius = r;
        b.center = apex;
    }
    return b;
}

}  // namespace clshade
