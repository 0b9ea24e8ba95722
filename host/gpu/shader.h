// clshade — the OpenCL shading path: scene -> device buffers -> resolve + shade kernels -> image.
#pragma once

#include <cstdint>
#include <vector>

#include "host/gpu/cl_runtime.h"
#include "host/gpu/gpu_types.h"
#include "host/raster/raster.h"
#include "loaders/image.h"
#include "loaders/scene.h"

namespace clshade {

// The scene's lights, packed per type for the shade kernel (kernels/clshade_types.h).
struct PackedLights {
    std::vector<ClsPointLight> points;
    std::vector<ClsSpotLight> spots;
    std::vector<ClsDirectionalLight> directionals;
    size_t count() const { return points.size() + spots.size() + directionals.size(); }
};
// Environment lights become directionals (host/environment.h): one per texel, or per median-cut
// region for "median-cut".
PackedLights pack_lights(const Scene& scene);


// How the shade kernel is laid out on the device; 0 = the device's default (16 lanes and
// 8-work-item groups on a CPU, 1 lane and 64-work-item groups elsewhere). Tests force the GPU
// layout on PoCL to check that the same kernels are right with one lane a work-item.
struct ShaderLayout {
    int lanes = 0;     // 1, 4, 8 or 16 (CLS_W)
    size_t local = 0;  // work-group size of the shade kernel
    bool fp64 = true;  // use doubles for the discontinuous decisions where the device has them
};

class KernelShader {
public:
    explicit KernelShader(ClRuntime& runtime, ShaderLayout layout = {});

    // SPEC §3 for every pixel of the visibility buffer, on the device.
    ShadedImage shade(const Scene& scene, const VisibilityBuffer& vis, bool want_aov = false);

    // The lane width and work-group size used on this device.
    int lanes() const { return lanes_; }
    bool uses_fp64() const { return fp64_; }
    size_t local_size() const { return local_; }

    // Points are padded to a multiple of this (lanes × work-group size).
    size_t padding() const { return static_cast<size_t>(lanes_) * local_; }

    // Lower level, for benchmarks and tests: shades a G-buffer already on the device (planes of
    // `stride` floats, stride a multiple of padding()) into `out` (3 planes of `stride`).
    void shade_gbuffer(const cl::Buffer& gbuf, size_t stride, const PackedLights& lights,
                       SpecularModel model, cl::Buffer& out);

    // Uploaded light buffers, reusable across shade_gbuffer calls.
    struct DeviceLights {
        cl::Buffer points, spots, directionals;
        cl_uint point_count = 0, spot_count = 0, directional_count = 0;
    };
    DeviceLights upload(const PackedLights& lights);
    void shade_gbuffer(const cl::Buffer& gbuf, size_t stride, const DeviceLights& lights,
                       SpecularModel model, cl::Buffer& out);

    ClRuntime& runtime() { return rt_; }
    cl::Program& program(SpecularModel model);

private:
    ClRuntime& rt_;
    int lanes_;
    size_t local_;
    bool fp64_ = false;
};

}  // namespace clshade
