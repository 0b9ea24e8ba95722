// clshade — shadow maps, the device side: one ClsShadowMap record a map (kernels/shadow.h) and
// its texels placed in one array that every map of the frame shares (copied there by
// upload_lights, host/gpu/device_scene.cpp).
#include <cstring>
#include <stdexcept>

#include "host/gpu/lights.h"

namespace clshade {

static_assert(sizeof(ClsShadowMap) == 96, "ClsShadowMap layout changed");
static_assert(alignof(ClsShadowMap) == 16, "shadow-map records must be float4-aligned");

namespace {
constexpr int kTile = CLS_SHADOW_TILE;
size_t padded(int resolution) { return (size_t(resolution) + kTile - 1) / kTile * kTile; }
}  // namespace

size_t device_shadow_texels(const ShadowMap& m) {
    return padded(m.resolution) * padded(m.resolution) * size_t(m.faces);
}

size_t shadow_tile_rows(const ShadowMap& m) {
    return padded(m.resolution) / kTile * size_t(m.faces);
}

void tile_shadow_texels(const ShadowMap& m, size_t row_begin, size_t row_end, float* dst) {
    const size_t R = size_t(m.resolution), P = padded(m.resolution), rows = P / kTile;
    for (size_t tr = row_begin; tr < row_end; ++tr) {
        const size_t face = tr / rows, ty = tr % rows;
        const float* src = m.depth.data() + face * R * R;
        float* tiles = dst + face * P * P + ty * kTile * P;  // this row of tiles: P / 4 tiles
        for (size_t y = 0; y < size_t(kTile); ++y) {
            const size_t j = ty * kTile + y;
            float* out = tiles + y * kTile;
            const float* row = j < R ? src + j * R : src;  // (a padding row reads nothing)
            size_t i = 0;
            if (j < R)  // whole tiles' rows: four floats at a time
                for (; i + kTile <= R; i += kTile)
                    std::memcpy(out + i * kTile, row + i, kTile * sizeof(float));
            for (; i < P; ++i)  // the last tile's row, padded, and padding rows
                out[(i / kTile) * kTile * kTile + i % kTile] =
                    j < R && i < R ? row[i] : ShadowMap::kEmpty;
        }
    }
}

float pack_shadow_map(const ShadowMap& m, PackedLights& out) {
    if (m.depth.size() != static_cast<size_t>(m.resolution) * m.resolution * m.faces)
        throw std::logic_error("pack_shadow_map: texel count");
    const size_t texels = device_shadow_texels(m);
    if (out.shadow_texel_count + texels > 0x7fffffffu)
        throw std::length_error("shadow maps: more than 2^31 texels in one frame");
    ClsShadowMap r{};
    r.origin = f4(m.origin.x, m.origin.y, m.origin.z, static_cast<float>(static_cast<int>(m.kind)));
    r.right = f4(m.right.x, m.right.y, m.right.z, m.scale);
    r.up = f4(m.up.x, m.up.y, m.up.z, static_cast<float>(m.resolution));
    r.forward = f4(m.forward.x, m.forward.y, m.forward.z, static_cast<float>(m.radius));
    r.bias = f4(m.bias, m.slope_bias, m.normal_offset, 0);
    r.offset = static_cast<cl_uint>(out.shadow_texel_count);
    out.shadow_texel_sources.push_back(&m);
    out.shadow_texel_count += texels;
    out.shadow_maps.push_back(r);
    return static_cast<float>(out.shadow_maps.size());
}

}  // namespace clshade
