#include "host/gpu/passes.h"

namespace clshade {

namespace {

// Kernel arguments by name: each pass lists its kernel's parameters once, in order.
class Args {
public:
    explicit Args(cl::Kernel& k) : k_(k) {}
    template <class T>
    Args& operator()(const T& value) {
        k_.setArg(index_++, value);
        return *this;
    }

private:
    cl::Kernel& k_;
    cl_uint index_ = 0;
};

}  // namespace

ResolvePass::ResolvePass(cl::Program& program)
    : geometry_(program, "resolve"),
      material_(program, "resolve_material"),
      texture_(program, "resolve_texture") {}

void ResolvePass::run(ClRuntime& rt, const DeviceScene& scene, const ClsCamera& camera,
                      const cl::Buffer& pixels, const cl::Buffer& prims, size_t count,
                      cl::Buffer& gbuf, size_t stride) {
    try {
        // kernels/resolve.cl, resolve(pixels, prims, count, positions, normals, triangles, camera,
        // gbuf, stride)
        Args geometry(geometry_);
        geometry(pixels)(prims)(static_cast<cl_uint>(count))(scene.positions)(scene.normals)(
            scene.triangles)(camera)(gbuf)(static_cast<cl_uint>(stride));
        rt.queue().enqueueNDRangeKernel(geometry_, cl::NullRange, cl::NDRange(stride),
                                        cl::NullRange);
        // resolve_material(prims, count, triangles, materials, constants, gbuf, stride)
        Args material(material_);
        material(prims)(static_cast<cl_uint>(count))(scene.triangles)(scene.materials)(
            scene.constants)(gbuf)(static_cast<cl_uint>(stride));
        rt.queue().enqueueNDRangeKernel(material_, cl::NullRange, cl::NDRange(stride),
                                        cl::NullRange);
        // kernels/texture.cl, resolve_texture(pixels, prims, count, positions, normals,
        // texcoords, triangles, materials, maps, textures, levels, texels, camera, constants,
        // filter, gbuf, stride): after resolve (whose N it perturbs for normal and bump maps)
        // and resolve_material (whose planes it multiplies).
        Args texture(texture_);
        texture(pixels)(prims)(static_cast<cl_uint>(count))(scene.positions)(scene.normals)(
            scene.texcoords)(scene.triangles)(scene.materials)(scene.maps)(scene.textures)(
            scene.levels)(scene.texels)(camera)(scene.constants)(scene.texture_filter)(
            gbuf)(static_cast<cl_uint>(stride));
        rt.queue().enqueueNDRangeKernel(texture_, cl::NullRange, cl::NDRange(stride),
                                        cl::NullRange);
        rt.queue().finish();
    } catch (const cl::Error& e) {
        throw ClError(std::string(e.what()) + " (resolve kernels)", e.err());
    }
}

ShadePass::ShadePass(cl::Program& program, int lanes, size_t local)
    : kernel_(program, "shade"), lanes_(lanes), local_(local) {
    static const cl_uint zero[2] = {0, 0};
    none_ =
        cl::Buffer(program.getInfo<CL_PROGRAM_CONTEXT>(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                   sizeof zero, const_cast<cl_uint*>(zero));
}

void ShadePass::run(ClRuntime& rt, const cl::Buffer& gbuf, size_t stride,
                    const DeviceLights& lights, cl::Buffer& out, const DeviceCulling* culling) {
    try {
        // kernels/shade.cl, shade(gbuf, stride, <records, count, culled, index, ranges> per
        // CLS_LIGHT_TYPES, shadow_maps, shadow_map_count, shadow_texels, out)
        Args args(kernel_);
        args(gbuf)(static_cast<cl_uint>(stride));
#define CLS_LIGHT_ARG(name, Record)                                                   \
    {                                                                                 \
        const bool culled = culling && culling->culled[kLightType_##name];            \
        args(lights.name)(lights.name##_count)(static_cast<cl_uint>(culled ? 1 : 0)); \
        args(culled ? culling->index[kLightType_##name]                               \
                    : none_)(culled ? culling->ranges[kLightType_##name] : none_);    \
    }
        CLS_LIGHT_TYPES(CLS_LIGHT_ARG)
#undef CLS_LIGHT_ARG
        args(lights.shadow_maps)(lights.shadow_map_count)(lights.shadow_texels);
        args(out);
        const size_t groups = stride / static_cast<size_t>(lanes_);
        rt.queue().enqueueNDRangeKernel(kernel_, cl::NullRange, cl::NDRange(groups),
                                        cl::NDRange(local_));
        rt.queue().finish();
    } catch (const cl::Error& e) {
        throw ClError(std::string(e.what()) + " (shade kernel)", e.err());
    }
}

FramePass::FramePass(cl::Program& program, int lanes, size_t local)
    : kernel_(program, "shade_frame"), lanes_(lanes), local_(local) {
    static const cl_uint zero[2] = {0, 0};
    none_ =
        cl::Buffer(program.getInfo<CL_PROGRAM_CONTEXT>(), CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                   sizeof zero, const_cast<cl_uint*>(zero));
}

void FramePass::run(ClRuntime& rt, const DeviceScene& scene, const ClsCamera& camera,
                    const cl::Buffer& pixels, const cl::Buffer& prims, size_t count,
                    const DeviceLights* lights, size_t stride, cl::Buffer& out, cl::Buffer* aov,
                    int planes, const DeviceCulling* culling) {
    try {
        // kernels/shade.cl, shade_frame(pixels, prims, count, positions, normals, triangles,
        // materials, camera, constants, <records, count, culled, index, ranges> per
        // CLS_LIGHT_TYPES, shadow_maps, shadow_map_count, shadow_texels, out, aov,
        // stored_planes, stride).
        Args args(kernel_);
        args(pixels)(prims)(static_cast<cl_uint>(count))(scene.positions)(scene.normals)(
            scene.triangles)(scene.materials)(camera)(scene.constants);
#define CLS_LIGHT_ARG(name, Record)                                                  \
    {                                                                                \
        const bool culled = lights && culling && culling->culled[kLightType_##name]; \
        if (lights)                                                                  \
            args(lights->name)(lights->name##_count);                                \
        else                                                                         \
            args(none_)(cl_uint(0));                                                 \
        args(static_cast<cl_uint>(culled ? 1 : 0));                                  \
        args(culled ? culling->index[kLightType_##name]                              \
                    : none_)(culled ? culling->ranges[kLightType_##name] : none_);   \
    }
        CLS_LIGHT_TYPES(CLS_LIGHT_ARG)
#undef CLS_LIGHT_ARG
        if (lights)
            args(lights->shadow_maps)(lights->shadow_map_count)(lights->shadow_texels);
        else
            args(none_)(cl_uint(0))(none_);
        // Without AOVs the kernel never touches `aov`; `out` stands in for the argument.
        args(out)(aov ? *aov : out)(cl_uint(aov ? planes : 0))(static_cast<cl_uint>(stride));
        const size_t groups = stride / static_cast<size_t>(lanes_);
        rt.queue().enqueueNDRangeKernel(kernel_, cl::NullRange, cl::NDRange(groups),
                                        cl::NDRange(local_));
        rt.queue().finish();
    } catch (const cl::Error& e) {
        throw ClError(std::string(e.what()) + " (frame kernel)", e.err());
    }
}

}  // namespace clshade
