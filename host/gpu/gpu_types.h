// clshade — the host's view of kernels/clshade_types.h, with the layout checks.
#pragma once

#include <cmath>
#include <limits>

#include "kernels/clshade_types.h"
#include "kernels/lights/lights.h"
#include "kernels/shadow.h"

namespace clshade {

// The kernels read these as float4 fields; both compilers must agree on every byte. (Each light
// record is checked beside its packing, host/gpu/lights/<type>.cpp.)
static_assert(sizeof(cl_float4) == 16, "cl_float4 must be 16 bytes");
static_assert(sizeof(ClsMaterial) == 64, "ClsMaterial layout changed");
static_assert(sizeof(ClsCamera) == 128, "ClsCamera layout changed");
static_assert(sizeof(ClsSceneConstants) == 16, "ClsSceneConstants layout changed");

// A subnormal float as 0 (|v| < FLT_MIN): every value handed to the kernels is normal or zero,
// so none of their operations starts from a subnormal operand (docs/performance.md).
inline float flush_subnormal(float v) {
    return std::fabs(v) < std::numeric_limits<float>::min() ? 0.0f : v;
}

inline cl_float4 f4(float x, float y, float z, float w) {
    cl_float4 v;
    v.s[0] = flush_subnormal(x);
    v.s[1] = flush_subnormal(y);
    v.s[2] = flush_subnormal(z);
    v.s[3] = flush_subnormal(w);
    return v;
}

// A double 3-vector (or 4-vector) as a float4 and the float4 of its residuals (value − float),
// for the kernels' double-precision decisions (kernels/clshade_types.h).
inline cl_float4 f4_hi(double x, double y, double z, double w = 0) {
    return f4(float(x), float(y), float(z), float(w));
}
inline cl_float4 f4_lo(double x, double y, double z, double w = 0) {
    return f4(float(x - double(float(x))), float(y - double(float(y))), float(z - double(float(z))),
              float(w - double(float(w))));
}

// A directional light toward unit vL (double) with radiance E.
inline ClsDirectionalLight directional_light(double vx, double vy, double vz, float r, float g,
                                             float b) {
    return {f4_hi(vx, vy, vz), f4(r, g, b, 0), f4_lo(vx, vy, vz)};
}

}  // namespace clshade
