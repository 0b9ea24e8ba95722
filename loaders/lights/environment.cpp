#include "loaders/lights/environment.h"

#include <nlohmann/json.hpp>

#include "common/math.h"
#include "loaders/environment.h"
#include "loaders/json_reader.h"
#include "loaders/lights/light.h"
#include "loaders/lights/median_cut.h"

namespace clshade {

namespace {
constexpr int kMaxImageSide = 16384;  // SPEC §2
}

EnvironmentLight EnvironmentLight::read(const JsonReader& r, const nlohmann::json& j,
                                        const std::string& at) {
    r.only_keys(j, at,
                {"type", "image", "scale", "rotation_deg", "resolution", "visible", "method",
                 "median_cut_lights", "shadows", "shadow_map"});
    EnvironmentLight l;
    l.image = r.existing_file(r.required(j, at, "image"), key_path(at, "image"));
    if (const auto* s = JsonReader::optional(j, "scale")) {
        const double v = r.number(*s, key_path(at, "scale"));
        if (v < 0.0) r.fail(key_path(at, "scale"), "must be >= 0, got " + fmt_number(v));
        l.scale = static_cast<float>(v);
    }
    if (const auto* s = JsonReader::optional(j, "rotation_deg"))
        l.rotation_deg = static_cast<float>(r.number(*s, key_path(at, "rotation_deg")));
    if (const auto* s = JsonReader::optional(j, "resolution")) {
        const std::string rp = key_path(at, "resolution");
        if (!s->is_array() || s->size() != 2)
            r.fail(rp, std::string("expected [width, height], got ") +
                           (s->is_array() ? "an array of " + std::to_string(s->size())
                                          : json_type_name(*s)));
        l.env_width = r.integer((*s)[0], index_path(rp, 0), 1, kMaxImageSide);
        l.env_height = r.integer((*s)[1], index_path(rp, 1), 1, kMaxImageSide);
    }
    if (const auto* s = JsonReader::optional(j, "visible"))
        l.visible = r.boolean(*s, key_path(at, "visible"));
    if (const auto* s = JsonReader::optional(j, "method")) {
        l.method = r.string(*s, key_path(at, "method"));
        if (l.method != "exact" && l.method != "median-cut")
            r.fail(key_path(at, "method"),
                   "expected \"exact\" or \"median-cut\", got \"" + l.method + "\"");
    }
    if (const auto* s = JsonReader::optional(j, "median_cut_lights"))
        l.median_cut_lights = r.integer(*s, key_path(at, "median_cut_lights"), 1, 65536);
    l.shadow = read_shadow_settings(r, j, at, kDefaultShadowResolution, kMaxShadowResolution);
    if (l.shadow.enabled && l.method != "median-cut")
        r.fail(key_path(at, "shadows"),
               "needs \"method\": \"median-cut\" (an exact environment is not shadowed)");
    const long long texels =
        static_cast<long long>(l.median_cut_lights) * l.shadow.resolution * l.shadow.resolution;
    if (l.shadow.enabled && texels > kMaxShadowTexels)
        r.fail(key_path(at, "shadow_map"),
               "median_cut_lights x resolution^2 = " + std::to_string(texels) +
                   " shadow-map texels, more than " + std::to_string(kMaxShadowTexels));
    return l;
}

void EnvironmentLight::load_assets(const LightLoadContext& ctx) {
    map = load_environment(ctx.scene_file, ctx.place, *this, ctx.warnings, ctx.cache);
    median_cut.reset();
    if (method == "median-cut" && map && scale != 0.0f)
        median_cut = std::make_shared<const std::vector<MedianCutLight>>(clshade::median_cut_lights(
            *map, glm::radians(static_cast<double>(rotation_deg)), scale, median_cut_lights));
}

LightBounds EnvironmentLight::bounds() const { return {}; }  // everywhere

}  // namespace clshade
