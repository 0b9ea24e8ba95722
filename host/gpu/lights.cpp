#include "host/gpu/lights.h"

namespace clshade {

size_t PackedLights::count() const {
    size_t n = 0;
#define CLS_COUNT(name, Record) n += name.size();
    CLS_LIGHT_TYPES(CLS_COUNT)
#undef CLS_COUNT
    return n;
}

PackedLights pack_lights(const Scene& scene) {
    PackedLights out;
    for (const Light& l : scene.lights) std::visit([&](const auto& t) { t.pack(out); }, l.params);
    return out;
}

std::vector<std::string> light_kernel_files() {
    std::vector<std::string> files = {"lights/incident.h", "ltc_table.h"};
#define CLS_FILE(name, Record) files.push_back("lights/" #name ".h");
    CLS_LIGHT_TYPES(CLS_FILE)
#undef CLS_FILE
    files.push_back("lights/lights.h");
    return files;
}

}  // namespace clshade
