/* clshade — point light (SPEC §3.2): the device record and the kernel function.
 * Packed by host/gpu/lights/point.cpp; the reference's own version: reference/lights/point.cpp. */
#ifndef CLS_LIGHTS_POINT_H
#define CLS_LIGHTS_POINT_H

#ifndef __OPENCL_C_VERSION__
#include "kernels/clshade_types.h"
#endif

typedef struct {
    CLS_FLOAT4 position_inv_range; /* xyz: P_L (world); w: 1/range, 0 = no range window */
    CLS_FLOAT4 intensity;          /* xyz: I (RGB); w: shadow slot, 1 + its map's index, 0 none */
} ClsPointLight;

#ifdef __OPENCL_C_VERSION__
/* d = ‖P_L − P‖, vL = (P_L − P)/d, E = I/d² · window(d). */
inline Incident point_incident(ClsPointLight light, float3W P) {
    return toward_position(light.position_inv_range, P);
}
inline float4 point_colour(ClsPointLight light) { return light.intensity; }
inline float point_shadow(ClsPointLight light) { return light.intensity.w; }
#ifdef CLS_FP64
inline intW point_lit_precise(ClsPointLight light, const float* pts) {
    return lit_toward_position(light.position_inv_range, pts);
}
#endif
#endif

#endif /* CLS_LIGHTS_POINT_H */
