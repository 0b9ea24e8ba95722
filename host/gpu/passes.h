// clshade — the kernels of a frame, one class a pass (CLBlast's habit: a routine names its
// kernels and owns its arguments). Each pass sets its own arguments by name and runs on the
// runtime's queue; the caller owns the buffers.
//
//   ResolvePass   visibility buffer points -> G-buffer planes (kernels/resolve.cl: `resolve`
//                 for P, N, V and their residuals, `resolve_material` for the material planes;
//                 kernels/texture.cl: `resolve_texture` for U, V and the textured materials)
//   ShadePass     G-buffer × lights -> linear RGB (kernels/shade.cl: `shade`)
//   FramePass     visibility buffer points × lights -> linear RGB, resolve and shade in one
//                 kernel with no G-buffer in memory; AOV planes when asked (`shade_frame`);
//                 untextured scenes only (textures and the uv AOV take the G-buffer path)
#pragma once

#include <array>

#include "host/gpu/cl_runtime.h"
#include "host/gpu/device_scene.h"
#include "host/gpu/gbuffer.h"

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

// One band's culled light lists on the device (host/gpu/light_culling.h): for a type with
// `culled` set, `index` holds the lists and `ranges` an (offset, count) uint2 a work-item; the
// other types visit every record.
struct DeviceCulling {
    std::array<bool, kLightTypeCount> culled{};
    std::array<cl::Buffer, kLightTypeCount> index, ranges;
};

class ShadePass {
public:
    ShadePass(cl::Program& program, int lanes, size_t local);
    // `stride` points (a multiple of lanes × local) of `gbuf` into `out`: 3 planes of `stride`.
    // With `culling`, its culled types visit their lists; without, every record.
    void run(ClRuntime& rt, const cl::Buffer& gbuf, size_t stride, const DeviceLights& lights,
             cl::Buffer& out, const DeviceCulling* culling = nullptr);

private:
    cl::Kernel kernel_;
    cl::Buffer none_;  // stands in for the lists of a type that is not culled
    int lanes_;
    size_t local_;
};

class FramePass {
public:
    FramePass(cl::Program& program, int lanes, size_t local);
    // Points [0, count) of `pixels`/`prims`, padded to `stride` (a multiple of lanes × local),
    // resolved and shaded into `out` (3 planes of `stride`); with `aov` non-null, the first
    // `planes` G-buffer planes into it (planes of `stride`): kAovPlaneCount for the AOVs, or
    // CLS_PLANE_COUNT to see the residuals too. `lights` null: no light at all (a resolve-only
    // pass, for the planes it stores); with `culling`, its culled types visit their lists.
    void run(ClRuntime& rt, const DeviceScene& scene, const ClsCamera& camera,
             const cl::Buffer& pixels, const cl::Buffer& prims, size_t count,
             const DeviceLights* lights, size_t stride, cl::Buffer& out, cl::Buffer* aov,
             int planes = kAovPlaneCount, const DeviceCulling* culling = nullptr);

private:
    cl::Kernel kernel_;
    cl::Buffer none_;  // stands in for absent records and light lists
    int lanes_;
    size_t local_;
};

}  // namespace clshade
