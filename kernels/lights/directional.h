/* clshade — directional light (SPEC §3.2), and every texel or median-cut light of an environment
 * (SPEC §3.3): the device record and the kernel function. Packed by host/gpu/lights/
 * directional.cpp and environment.cpp; the reference's own versions: reference/lights/. */
#ifndef CLS_LIGHTS_DIRECTIONAL_H
#define CLS_LIGHTS_DIRECTIONAL_H

#ifndef __OPENCL_C_VERSION__
#include "kernels/clshade_types.h"
#endif

typedef struct {
    CLS_FLOAT4 to_light; /* xyz: vL = −normalize(direction), rounded to float; w: shadow slot, 1 +
                            its map's index, 0 none */
    CLS_FLOAT4 radiance; /* xyz: E (RGB); w: unused (0) */
    CLS_FLOAT4 to_light_lo; /* xyz: vL − to_light (the double-precision residual); w: unused */
} ClsDirectionalLight;

#ifdef __OPENCL_C_VERSION__
/* vL = −normalize(direction) (precomputed by the host), E = radiance. */
inline Incident directional_incident(ClsDirectionalLight light, float3W P) {
    Incident in;
    in.vL.x = (floatW)light.to_light.x;
    in.vL.y = (floatW)light.to_light.y;
    in.vL.z = (floatW)light.to_light.z;
    in.attenuation = (floatW)1.0f;
    return in;
}
inline float4 directional_colour(ClsDirectionalLight light) { return light.radiance; }
inline float directional_shadow(ClsDirectionalLight light) { return light.to_light.w; }
#ifdef CLS_FP64
/* The double-precision sign of N·vL, vL = to_light + to_light_lo. */
inline intW directional_lit_precise(ClsDirectionalLight light, const float* pts) {
    double3W N = load_precise(pts, CLS_PLANE_NX, CLS_PLANE_NX_LO);
    return positiveW(N.x * ((double)light.to_light.x + (double)light.to_light_lo.x) +
                     N.y * ((double)light.to_light.y + (double)light.to_light_lo.y) +
                     N.z * ((double)light.to_light.z + (double)light.to_light_lo.z));
}
#endif
#endif

#endif /* CLS_LIGHTS_DIRECTIONAL_H */
