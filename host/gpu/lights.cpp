#include "host/gpu/lights.h"

namespace clshade {

size_t PackedLights::count() const {
    size_t n = 0;
#define CLS_COUNT(name, Record) n += name.size();
    CLS_LIGHT_TYPES(CLS_COUNT)
#undef CLS_COUNT
    return n;
}

void PackedLights::bound_new_records(const LightBounds& b) {
#define CLS_BOUND(name, Record) name##_bounds.resize(name.size(), b);
    CLS_LIGHT_TYPES(CLS_BOUND)
#undef CLS_BOUND
}

namespace {
// A record's shadow slot (kernels/lights/<type>.h, <type>_shadow).
void set_shadow_slot(ClsPointLight& r, float slot) { r.intensity.s[3] = slot; }
void set_shadow_slot(ClsSpotLight& r, float slot) { r.shadow.s[0] = slot; }
void set_shadow_slot(ClsDirectionalLight& r, float slot) { r.to_light.s[3] = slot; }
}  // namespace

PackedLights pack_lights(const Scene& scene, const ShadowMaps* shadows) {
    PackedLights out;
    for (size_t i = 0; i < scene.lights.size(); ++i) {
        const Light& l = scene.lights[i];
#define CLS_BEFORE(name, Record) const size_t name##_before = out.name.size();
        CLS_DIRECTION_LIGHT_TYPES(CLS_BEFORE)
#undef CLS_BEFORE
        std::visit([&](const auto& t) { t.pack(out); }, l.params);
        out.bound_new_records(l.bounds());
        if (!shadows || i >= shadows->per_light.size() || shadows->per_light[i].empty()) continue;
        const std::vector<ShadowMap>& maps = shadows->per_light[i];
        size_t next = 0;  // the light's records, in the order it packed them, take its maps
#define CLS_SLOTS(name, Record)                                                    \
    for (size_t k = name##_before; k < out.name.size() && next < maps.size(); ++k) \
        set_shadow_slot(out.name[k], pack_shadow_map(maps[next++], out));
        CLS_DIRECTION_LIGHT_TYPES(CLS_SLOTS)  // area lights cast no shadows (SPEC §3.4)
#undef CLS_SLOTS
    }
    return out;
}

std::vector<std::string> light_kernel_files() {
    std::vector<std::string> files = {"lights/incident.h", "ltc_table.h", "shadow.h"};
#define CLS_FILE(name, Record) files.push_back("lights/" #name ".h");
    CLS_LIGHT_TYPES(CLS_FILE)
#undef CLS_FILE
    files.push_back("lights/lights.h");
    return files;
}

}  // namespace clshade
