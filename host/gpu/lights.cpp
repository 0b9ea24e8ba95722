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

PackedLights pack_lights(const Scene& scene) {
    PackedLights out;
    for (const Light& l : scene.lights) {
        std::visit([&](const auto& t) { t.pack(out); }, l.params);
        out.bound_new_records(l.bounds());
    }
    return out;
}

std::vector<std::string> light_kernel_files() {
    std::vector<std::string> files = {"lights/incident.h"};
#define CLS_FILE(name, Record) files.push_back("lights/" #name ".h");
    CLS_LIGHT_TYPES(CLS_FILE)
#undef CLS_FILE
    files.push_back("lights/lights.h");
    return files;
}

}  // namespace clshade
