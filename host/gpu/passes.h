// clshade — the kernels of a frame, one class a pass (CLBlast's habit: a routine names its
// kernels and owns its arguments). Each pass sets its own arguments by name and runs on the
// runtime's queue; the caller owns the buffers.
//
//   ResolvePass   visibility buffer points -> G-buffer planes (kernels/resolve.cl: `resolve`
//                 for P, N, V and their residuals, `resolve_material` for the material planes;
//                 kernels/texture.cl: `resolve_texture` for U, V and the textured materials)
//   ShadePass     G-buffer × lights -> linear RGB (kernels/shade.cl)
#pragma once

#include "host/gpu/cl_runtime.h"
#include "host/gpu/device_scene.h"

namespace clshade {

class ResolvePass {
public:
    explicit ResolvePass(cl::Program& program);
    // Points [0, count) of `pixels`/`prims` into `gbuf` (planes of `stride`); points [count,
    // stride) are written as zeros (the shade kernel's padding).
    void run(ClRuntime& rt, const DeviceScene& scene, const ClsCamera& camera,
             const cl::Buffer& pixels, const cl::Buffer& prims, size_t count, cl::Buffer& gbuf,
             size_t stride);

private:
    cl::Kernel geometry_, material_, texture_;
};

class ShadePass {
public:
    ShadePass(cl::Program& program, int lanes, size_t local);
    // `stride` points (a multiple of lanes × local) of `gbuf` into `out`: 3 planes of `stride`.
    void run(ClRuntime& rt, const cl::Buffer& gbuf, size_t stride, const DeviceLights& lights,
             cl::Buffer& out);

private:
    cl::Kernel kernel_;
    int lanes_;
    size_t local_;
};

}  // namespace clshade
