// clshade — a light of the scene: one type out of the list below, each type one unit.
//
// Every light type is a struct with the same small interface (pbrt-v4's habit: reading one
// teaches you all of them). Its parts live side by side, one file per layer, so that the layers
// stay apart (the reference shares no code with the kernels, loaders know no OpenCL):
//
//   loaders/lights/<type>.h/.cpp    the parameters as the scene file states them; `read` (JSON
//                                   parsing and validation, errors naming the key path),
//                                   `load_assets` (files the light names), `bounds` (for culling)
//   host/gpu/lights/<type>.cpp      `pack`: the device record(s) the shade kernel reads, and
//                                   `kernel_flops`, the cost of one evaluation (bench/)
//   kernels/lights/<type>.h         the device record (declared once for host and kernel) and the
//                                   kernel function: <type>_incident, <type>_colour, ...
//   reference/lights/<type>.cpp     `reference_contribution`: SPEC §3 for this type, in double,
//                                   written from the SPEC and not from the kernel
//
// Adding a type: its four files, one entry in LightParams below, and one in CLS_LIGHT_TYPES
// (kernels/lights/lights.h) when it has a device record of its own. docs/design.md, "Lights".
#pragma once

#include <string>
#include <variant>
#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json_fwd.hpp>

namespace clshade {

class AssetCache;
class JsonReader;
struct PackedLights;  // host/gpu/lights.h

namespace reference {
struct SurfacePoint;  // reference/reference.h
struct Shading;       // reference/model.h
}  // namespace reference

// Where a light can reach: outside it the light contributes exactly 0 (SPEC §3.7's culling may
// drop it there). `infinite`: everywhere (directional and environment lights, and point and spot
// lights without a range). `none`: nowhere (a point or spot light of intensity 0).
struct LightBounds {
    bool infinite = true;
    bool none = false;
    glm::dvec3 center{0.0};
    double radius = 0.0;
};

// What loading a light's files needs: the scene file and the light's place in it for errors,
// the scene's warnings, and the batch's asset cache (may be null).
struct LightLoadContext {
    const std::string& scene_file;
    const std::string& place;  // "lights[2]"
    std::vector<std::string>& warnings;
    AssetCache* cache = nullptr;
};

}  // namespace clshade

#include "loaders/lights/area.h"
#include "loaders/lights/directional.h"
#include "loaders/lights/environment.h"
#include "loaders/lights/point.h"
#include "loaders/lights/spot.h"

namespace clshade {

// The list of light types. The order is the order of the scene's JSON names in messages only.
using LightParams =
    std::variant<PointLight, SpotLight, DirectionalLight, EnvironmentLight, AreaLight>;

struct Light {
    LightParams params;

    Light() = default;
    template <class T, class = std::enable_if_t<!std::is_same_v<std::decay_t<T>, Light>>>
    Light(T&& p) : params(std::forward<T>(p)) {}  // NOLINT: a PointLight is a Light

    template <class T>
    bool is() const {
        return std::holds_alternative<T>(params);
    }
    template <class T>
    const T* as() const {
        return std::get_if<T>(&params);
    }
    template <class T>
    T* as() {
        return std::get_if<T>(&params);
    }
    // The JSON "type": "point", "spot", ...
    const char* type_name() const;
    LightBounds bounds() const;
    // Its "shadows"/"shadow_map" settings (SPEC §3.5), or null for a type that has none.
    const ShadowSettings* shadow_settings() const;
    // Whether shadows are on for it ("shadows": true).
    bool shadowed() const {
        const ShadowSettings* s = shadow_settings();
        return s && s->enabled;
    }
};

// "point, spot, directional or environment", for messages.
std::string light_type_list();

// lights[i] of a scene file: dispatches on "type" to the type's `read`.
Light read_light(const JsonReader& r, const nlohmann::json& j, const std::string& at);

}  // namespace clshade
