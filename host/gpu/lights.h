// clshade — the scene's lights as the shade kernel reads them: one record array per type of
// CLS_LIGHT_TYPES (kernels/lights/lights.h), filled by each light type's `pack`
// (host/gpu/lights/<type>.cpp).
#pragma once

#include <string>
#include <vector>

#include "host/gpu/gpu_types.h"
#include "loaders/scene.h"
#include "loaders/shadow.h"

namespace clshade {

// The types of CLS_LIGHT_TYPES by number, in their order.
enum LightTypeIndex : int {
#define CLS_TYPE_INDEX(name, Record) kLightType_##name,
    CLS_LIGHT_TYPES(CLS_TYPE_INDEX)
#undef CLS_TYPE_INDEX
        kLightTypeCount
};

struct PackedLights {
    // A type's records and, beside each, where the light it came from can reach (SPEC §3.7's
    // culling: LightBounds of loaders/lights/; infinite unless the light says otherwise).
#define CLS_PACKED_FIELD(name, Record) \
    std::vector<Record> name;          \
    std::vector<LightBounds> name##_bounds;
    CLS_LIGHT_TYPES(CLS_PACKED_FIELD)
#undef CLS_PACKED_FIELD
    // The shadow maps that shadowed records point to (their slot: 1 + the index here), and
    // their texels, in that order: each map's ClsShadowMap::offset is where its texels start in
    // the device's one texel array, in 4 × 4 tiles (host/gpu/shadows.cpp). The texels are not
    // copied here: they stay in the ShadowMaps given to pack_lights, which must outlive the
    // upload (upload_lights copies them once, tiled, straight into the device buffer).
    std::vector<ClsShadowMap> shadow_maps;
    std::vector<const ShadowMap*> shadow_texel_sources;
    size_t shadow_texel_count = 0;
    size_t count() const;  // records of every type
    // Gives every record added since the last call that has no bounds yet the bounds `b`.
    void bound_new_records(const LightBounds& b);
};

// Every light's records, in scene order within each type, with their lights' bounds. With
// `shadows`, each shadowed light's records carry the slot of their map (one map a record: a
// median-cut environment's K lights have K maps).
PackedLights pack_lights(const Scene& scene, const ShadowMaps* shadows = nullptr);

// Appends map `m` to `out` (its record, and its texels by reference) and returns its slot
// (1 + its index).
float pack_shadow_map(const ShadowMap& m, PackedLights& out);

// A map's texels on the device: each face's R × R texels padded to a multiple of
// CLS_SHADOW_TILE a side and stored in CLS_SHADOW_TILE² tiles (kernels/shadow.h,
// shadow_texel_offset), tiles row-major; the padding holds ShadowMap::kEmpty.
size_t device_shadow_texels(const ShadowMap& m);
// Its rows of tiles, every face's: faces × padded R / CLS_SHADOW_TILE.
size_t shadow_tile_rows(const ShadowMap& m);
// Writes rows of tiles [row_begin, row_end) of every face (a face has padded R / 4 of them,
// counted face after face) of m into dst, which points at the map's first device texel.
void tile_shadow_texels(const ShadowMap& m, size_t row_begin, size_t row_end, float* dst);

// The kernel files of the light types, in the order a program concatenates them:
// lights/incident.h, ltc_table.h (area lights' data), lights/<name>.h for each type,
// lights/lights.h.
std::vector<std::string> light_kernel_files();

}  // namespace clshade
