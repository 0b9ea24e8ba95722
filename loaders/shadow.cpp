#include "loaders/shadow.h"

#include <nlohmann/json.hpp>

#include "loaders/json_reader.h"

namespace clshade {

namespace {
constexpr int kMinResolution = 16;
constexpr double kMaxBias = 64.0;  // texels: beyond this a bias only hides shadows
constexpr int kMaxRadius = 8;

double bias_value(const JsonReader& r, const nlohmann::json& j, const std::string& place) {
    const double v = r.number(j, place);
    if (v < 0.0 || v > kMaxBias)
        r.fail(place, "must be in [0, " + fmt_number(kMaxBias) + "] texels, got " + fmt_number(v));
    return v;
}
}  // namespace

ShadowSettings read_shadow_settings(const JsonReader& r, const nlohmann::json& j,
                                    const std::string& at, int default_resolution,
                                    int max_resolution) {
    ShadowSettings s;
    s.resolution = default_resolution;
    if (const auto* e = JsonReader::optional(j, "shadows"))
        s.enabled = r.boolean(*e, key_path(at, "shadows"));
    const auto* m = JsonReader::optional(j, "shadow_map");
    if (!m) return s;
    const std::string mp = key_path(at, "shadow_map");
    r.expect_object(*m, mp);
    r.only_keys(*m, mp, {"resolution", "filter", "radius", "bias", "slope_bias", "normal_offset"});
    if (const auto* v = JsonReader::optional(*m, "resolution"))
        s.resolution = r.integer(*v, key_path(mp, "resolution"), kMinResolution, max_resolution);
    if (const auto* v = JsonReader::optional(*m, "filter")) {
        const std::string f = r.string(*v, key_path(mp, "filter"));
        if (f == "hard")
            s.filter = ShadowSettings::Filter::Hard;
        else if (f == "pcf")
            s.filter = ShadowSettings::Filter::Pcf;
        else
            r.fail(key_path(mp, "filter"), "expected \"hard\" or \"pcf\", got \"" + f + "\"");
    }
    if (const auto* v = JsonReader::optional(*m, "radius")) {
        s.radius = r.integer(*v, key_path(mp, "radius"), 1, kMaxRadius);
        if (s.filter == ShadowSettings::Filter::Hard)
            r.fail(key_path(mp, "radius"), "applies to \"filter\": \"pcf\" only");
    }
    if (const auto* v = JsonReader::optional(*m, "bias"))
        s.bias = bias_value(r, *v, key_path(mp, "bias"));
    if (const auto* v = JsonReader::optional(*m, "slope_bias"))
        s.slope_bias = bias_value(r, *v, key_path(mp, "slope_bias"));
    if (const auto* v = JsonReader::optional(*m, "normal_offset"))
        s.normal_offset = bias_value(r, *v, key_path(mp, "normal_offset"));
    return s;
}

void cube_face_axes(int face, glm::vec3& right, glm::vec3& up, glm::vec3& forward) {
    // forward = ±axis; up = +Y for the X and Z faces, +Z for the Y faces; right = forward × up.
    const float s = (face & 1) ? -1.0f : 1.0f;
    switch (face >> 1) {
        case 0:
            forward = {s, 0, 0};
            up = {0, 1, 0};
            break;
        case 1:
            forward = {0, s, 0};
            up = {0, 0, 1};
            break;
        default:
            forward = {0, 0, s};
            up = {0, 1, 0};
            break;
    }
    right = glm::cross(forward, up);
}

}  // namespace clshade
