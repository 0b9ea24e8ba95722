// clshade — shadow maps, the device side: one ClsShadowMap record a map (kernels/shadow.h) and
// its texels placed in one array that every map of the frame shares (copied there by
// upload_lights, host/gpu/device_scene.cpp).
#include <stdexcept>

#include "host/gpu/lights.h"

namespace clshade {

static_assert(sizeof(ClsShadowMap) == 96, "ClsShadowMap layout changed");
static_assert(alignof(ClsShadowMap) == 16, "shadow-map records must be float4-aligned");

float pack_shadow_map(const ShadowMap& m, PackedLights& out) {
    const size_t texels = static_cast<size_t>(m.resolution) * m.resolution * m.faces;
    if (m.depth.size() != texels) throw std::logic_error("pack_shadow_map: texel count");
    if (out.shadow_texel_count + texels > 0x7fffffffu)
        throw std::length_error("shadow maps: more than 2^31 texels in one frame");
    ClsShadowMap r{};
    r.origin = f4(m.origin.x, m.origin.y, m.origin.z, static_cast<float>(static_cast<int>(m.kind)));
    r.right = f4(m.right.x, m.right.y, m.right.z, m.scale);
    r.up = f4(m.up.x, m.up.y, m.up.z, static_cast<float>(m.resolution));
    r.forward = f4(m.forward.x, m.forward.y, m.forward.z, static_cast<float>(m.radius));
    r.bias = f4(m.bias, m.slope_bias, m.normal_offset, 0);
    r.offset = static_cast<cl_uint>(out.shadow_texel_count);
    out.shadow_texel_sources.push_back(&m.depth);
    out.shadow_texel_count += texels;
    out.shadow_maps.push_back(r);
    return static_cast<float>(out.shadow_maps.size());
}

}  // namespace clshade
