/* clshade — spot light (SPEC §3.2): the device record and the kernel function.
 * Packed by host/gpu/lights/spot.cpp; the reference's own version: reference/lights/spot.cpp. */
#ifndef CLS_LIGHTS_SPOT_H
#define CLS_LIGHTS_SPOT_H

#ifndef __OPENCL_C_VERSION__
#include "kernels/clshade_types.h"
#endif

typedef struct {
    CLS_FLOAT4 position_inv_range; /* xyz: P_L; w: 1/range, 0 = no range window */
    CLS_FLOAT4 intensity;          /* xyz: I (RGB); w: cos(total_width) */
    CLS_FLOAT4 direction; /* xyz: normalize(D), where the spot points; w: 1/(cosF − cosT) */
    CLS_FLOAT4 shadow;    /* x: shadow slot, 1 + its map's index, 0 none; yzw: 0 */
} ClsSpotLight;

#ifdef __OPENCL_C_VERSION__
/* pbrt-v3 SpotLight::Falloff: 0 below cos(total width), 1 above cos(falloff start), δ⁴ between,
 * δ = (cosθ − cosT)/(cosF − cosT). cos_total = cosT, inv_band = 1/(cosF − cosT). */
inline floatW spot_falloff(floatW cos_theta, float cos_total, float inv_band) {
    floatW delta = clamp((cos_theta - cos_total) * inv_band, 0.0f, 1.0f);
    floatW d2 = delta * delta;
    return d2 * d2;
}

/* A point light times the falloff of cosθ = (−vL)·normalize(D). */
inline Incident spot_incident(ClsSpotLight light, float3W P) {
    Incident in = toward_position(light.position_inv_range, P);
    floatW cos_theta =
        -(in.vL.x * light.direction.x + in.vL.y * light.direction.y + in.vL.z * light.direction.z);
    in.attenuation *= spot_falloff(cos_theta, light.intensity.w, light.direction.w);
    return in;
}
inline float4 spot_colour(ClsSpotLight light) { return light.intensity; }
inline float spot_shadow(ClsSpotLight light) { return light.shadow.x; }
#ifdef CLS_FP64
inline intW spot_lit_precise(ClsSpotLight light, const float* pts) {
    return lit_toward_position(light.position_inv_range, pts);
}
#endif
#endif

#endif /* CLS_LIGHTS_SPOT_H */
