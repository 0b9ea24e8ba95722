// clshade — the scene's lights as the shade kernel reads them: one record array per type of
// CLS_LIGHT_TYPES (kernels/lights/lights.h), filled by each light type's `pack`
// (host/gpu/lights/<type>.cpp).
#pragma once

#include <string>
#include <vector>

#include "host/gpu/gpu_types.h"
#include "loaders/scene.h"

namespace clshade {

struct PackedLights {
#define CLS_PACKED_FIELD(name, Record) std::vector<Record> name;
    CLS_LIGHT_TYPES(CLS_PACKED_FIELD)
#undef CLS_PACKED_FIELD
    size_t count() const;  // records of every type
};

// Every light's records, in scene order within each type.
PackedLights pack_lights(const Scene& scene);

// The kernel files of the light types, in the order a program concatenates them:
// lights/incident.h, ltc_table.h (area lights' data), lights/<name>.h for each type,
// lights/lights.h.
std::vector<std::string> light_kernel_files();

}  // namespace clshade
