#include "common/math.h"
#include "host/gpu/shader.h"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "loaders/camera.h"
#include "host/gpu/environment.h"

namespace clshade {

namespace {


// Every program is the shared types, the lane-width helpers, the model's terms, the lights
// and the kernels, in this order (kernels/ files are concatenated, not #included).
const std::vector<std::string> kProgramFiles = {"clshade_types.h", "simd.h",   "brdf.h",
                                                "lights.h",        "resolve.cl", "shade.cl"};

cl::Buffer make_buffer(cl::Context& ctx, cl_mem_flags flags, size_t bytes, const void* data) {
    // A zero-size buffer is invalid in OpenCL: one float stands in so kernel args stay valid.
    if (bytes == 0) {
        static const float zero = 0;
        return cl::Buffer(ctx, flags | CL_MEM_COPY_HOST_PTR, sizeof zero, const_cast<float*>(&zero));
    }
    if (data) flags |= CL_MEM_COPY_HOST_PTR;
    return cl::Buffer(ctx, flags, bytes, const_cast<void*>(data));
}

template <class T>
cl::Buffer upload_vector(cl::Context& ctx, const std::vector<T>& v) {
    return make_buffer(ctx, CL_MEM_READ_ONLY, v.size() * sizeof(T), v.data());
}

size_t round_up(size_t n, size_t m) { return (n + m - 1) / m * m; }

}  // namespace

PackedLights pack_lights(const Scene& scene) {
    PackedLights out;
    for (const Light& l : scene.lights) {
        float inv_range = l.range > 0 ? 1.0f / l.range : 0.0f;
        switch (l.type) {
            case LightType::Point:
                out.points.push_back({f4(l.position.x, l.position.y, l.position.z, inv_range),
                                      f4(l.intensity.x, l.intensity.y, l.intensity.z, 0)});
                break;
            case LightType::Spot: {
                double cos_total = std::cos(l.total_width_deg * kPiF / 180.0);
                double cos_falloff = std::cos(l.falloff_start_deg * kPiF / 180.0);
                double band = cos_falloff - cos_total;
                // falloff_start == total_width: a hard edge, δ jumps from 0 to 1.
                float inv_band = band > 1e-12 ? static_cast<float>(1.0 / band) : 1e30f;
                glm::vec3 d = glm::normalize(l.direction);
                out.spots.push_back(
                    {f4(l.position.x, l.position.y, l.position.z, inv_range),
                     f4(l.intensity.x, l.intensity.y, l.intensity.z, static_cast<float>(cos_total)),
                     f4(d.x, d.y, d.z, inv_band)});
                break;
            }
            case LightType::Directional: {
                glm::dvec3 to_light = -glm::normalize(glm::dvec3(l.direction));  // in double: the
                out.directionals.push_back(directional_light(  // kernel's sign test uses the residual
                    to_light.x, to_light.y, to_light.z, l.intensity.x, l.intensity.y, l.intensity.z));
                break;
            }
            case LightType::Environment:  // texels (or median-cut regions) -> directionals
                append_environment_lights(l, out.directionals);
                break;
        }
    }
    return out;
}

KernelShader::KernelShader(ClRuntime& runtime, ShaderLayout layout) : rt_(runtime) {
    // CPU (PoCL): 16 lanes a work-item, as AVX-512 holds 16 floats; GPUs vectorise across
    // work-items, so one lane each and a conventional work-group.
    lanes_ = layout.lanes ? layout.lanes : rt_.is_cpu() ? 16 : 1;
    local_ = layout.local ? layout.local : rt_.is_cpu() ? 8 : 64;
    if (lanes_ != 1 && lanes_ != 4 && lanes_ != 8 && lanes_ != 16)
        throw std::invalid_argument("KernelShader: lanes must be 1, 4, 8 or 16");
    // Doubles, where the device has them, for the decisions the model makes discontinuous
    // (kernels/simd.h, CLS_FP64); a device without them decides in float.
    const std::string ext = rt_.device().device.getInfo<CL_DEVICE_EXTENSIONS>();
    fp64_ = layout.fp64 && ext.find("cl_khr_fp64") != std::string::npos;
}

cl::Program& KernelShader::program(SpecularModel model) {
    std::string options = "-DCLS_W=" + std::to_string(lanes_);
    if (model == SpecularModel::Phong) options += " -DCLS_SPECULAR_PHONG";
    if (fp64_) options += " -DCLS_FP64";
    return rt_.program(kProgramFiles, options);
}

KernelShader::DeviceLights KernelShader::upload(const PackedLights& lights) {
    DeviceLights d;
    d.points = upload_vector(rt_.context(), lights.points);
    d.spots = upload_vector(rt_.context(), lights.spots);
    d.directionals = upload_vector(rt_.context(), lights.directionals);
    d.point_count = static_cast<cl_uint>(lights.points.size());
    d.spot_count = static_cast<cl_uint>(lights.spots.size());
    d.directional_count = static_cast<cl_uint>(lights.directionals.size());
    return d;
}

void KernelShader::shade_gbuffer(const cl::Buffer& gbuf, size_t stride, const PackedLights& lights,
                                 SpecularModel model, cl::Buffer& out) {
    shade_gbuffer(gbuf, stride, upload(lights), model, out);
}

void KernelShader::shade_gbuffer(const cl::Buffer& gbuf, size_t stride, const DeviceLights& lights,
                                 SpecularModel model, cl::Buffer& out) {
    try {
        cl::Kernel k(program(model), "shade");
        k.setArg(0, gbuf);
        k.setArg(1, static_cast<cl_uint>(stride));
        k.setArg(2, lights.points);
        k.setArg(3, lights.point_count);
        k.setArg(4, lights.spots);
        k.setArg(5, lights.spot_count);
        k.setArg(6, lights.directionals);
        k.setArg(7, lights.directional_count);
        k.setArg(8, out);
        size_t groups = stride / lanes_;
        rt_.queue().enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange(groups), cl::NDRange(local_));
        rt_.queue().finish();
    } catch (const cl::Error& e) {
        throw ClError(std::string(e.what()) + " (shade kernel)", e.err());
    }
}

ShadedImage KernelShader::shade(const Scene& scene, const VisibilityBuffer& vis, bool want_aov) {
    auto start = std::chrono::steady_clock::now();
    ShadedImage img;
    img.width = vis.width;
    img.height = vis.height;
    const size_t pixels = static_cast<size_t>(vis.width) * vis.height;
    img.rgb.resize(pixels * 3);
    img.covered.assign(pixels, 0);

    // Compact the covered pixels: the kernels see only shading points.
    std::vector<cl_uint> pixel_ids, prims;
    pixel_ids.reserve(pixels);
    prims.reserve(pixels);
    for (size_t p = 0; p < pixels; ++p)
        if (vis.prim[p] != VisibilityBuffer::kMiss) {
            pixel_ids.push_back(static_cast<cl_uint>(p));
            prims.push_back(vis.prim[p]);
            img.covered[p] = 1;
        }
    const size_t count = pixel_ids.size();
    const size_t stride = std::max(round_up(count, padding()), padding());

    // Scene buffers: flat float positions/normals, 7 uints a triangle, materials.
    std::vector<float> positions(scene.positions.size() * 3), normals(scene.normals.size() * 3);
    for (size_t i = 0; i < scene.positions.size(); ++i)
        for (int c = 0; c < 3; ++c) positions[i * 3 + c] = scene.positions[i][c];
    for (size_t i = 0; i < scene.normals.size(); ++i)
        for (int c = 0; c < 3; ++c) normals[i * 3 + c] = scene.normals[i][c];
    std::vector<cl_uint> tris(scene.triangles.size() * 7);
    for (size_t t = 0; t < scene.triangles.size(); ++t) {
        const Triangle& tr = scene.triangles[t];
        for (int c = 0; c < 3; ++c) {
            tris[t * 7 + c] = tr.vertex[c];
            tris[t * 7 + 3 + c] = tr.normal[0] == Triangle::kNoNormal ? Triangle::kNoNormal
                                                                       : tr.normal[c];
        }
        tris[t * 7 + 6] = tr.material;
    }
    std::vector<ClsMaterial> mats;
    for (const Material& m : scene.materials) {
        float illum = m.illum == 0 ? 0.0f : m.illum == 1 ? 1.0f : 2.0f;  // others shade as 2
        mats.push_back({f4(m.Ka.x, m.Ka.y, m.Ka.z, m.Ns), f4(m.Kd.x, m.Kd.y, m.Kd.z, illum),
                        f4(m.Ks.x, m.Ks.y, m.Ks.z, 0), f4(m.Ke.x, m.Ke.y, m.Ke.z, 0)});
    }
    CameraFrame cf = make_camera_frame(scene.camera);
    ClsCamera cam;
    cam.eye = f4_hi(cf.eye.x, cf.eye.y, cf.eye.z, vis.width);
    cam.forward = f4_hi(cf.forward.x, cf.forward.y, cf.forward.z, vis.height);
    cam.right = f4_hi(cf.right.x, cf.right.y, cf.right.z, cf.tan_half_x);
    cam.up = f4_hi(cf.up.x, cf.up.y, cf.up.z, cf.tan_half_y);
    cam.eye_lo = f4_lo(cf.eye.x, cf.eye.y, cf.eye.z);
    cam.forward_lo = f4_lo(cf.forward.x, cf.forward.y, cf.forward.z);
    cam.right_lo = f4_lo(cf.right.x, cf.right.y, cf.right.z, cf.tan_half_x);
    cam.up_lo = f4_lo(cf.up.x, cf.up.y, cf.up.z, cf.tan_half_y);
    ClsSceneConstants constants;
    constants.ambient = f4(scene.ambient.x, scene.ambient.y, scene.ambient.z, 0);

    std::vector<float> gbuf_host;
    std::vector<float> out_host(3 * stride);
    try {
        cl::Context& ctx = rt_.context();
        cl::Buffer b_pixels = upload_vector(ctx, pixel_ids);
        cl::Buffer b_prims = upload_vector(ctx, prims);
        cl::Buffer b_pos = upload_vector(ctx, positions);
        cl::Buffer b_nrm = upload_vector(ctx, normals);
        cl::Buffer b_tris = upload_vector(ctx, tris);
        cl::Buffer b_mats = upload_vector(ctx, mats);
        // Written whole by resolve: its points [count, stride) are the zeros that pad the
        // shade kernel's last work-items, so the host neither fills nor uploads anything.
        const size_t gbuf_floats = CLS_PLANE_COUNT * stride;
        cl::Buffer b_gbuf(ctx, CL_MEM_READ_WRITE, gbuf_floats * sizeof(float));
        cl::Buffer b_out(ctx, CL_MEM_WRITE_ONLY, out_host.size() * sizeof(float));

        if (count > 0) {
            // Geometry and material planes in two kernels (kernels/resolve.cl says why).
            cl::Kernel resolve(program(scene.specular), "resolve");
            resolve.setArg(0, b_pixels);
            resolve.setArg(1, b_prims);
            resolve.setArg(2, static_cast<cl_uint>(count));
            resolve.setArg(3, b_pos);
            resolve.setArg(4, b_nrm);
            resolve.setArg(5, b_tris);
            resolve.setArg(6, cam);
            resolve.setArg(7, b_gbuf);
            resolve.setArg(8, static_cast<cl_uint>(stride));
            rt_.queue().enqueueNDRangeKernel(resolve, cl::NullRange, cl::NDRange(stride),
                                             cl::NullRange);
            cl::Kernel resolve_material(program(scene.specular), "resolve_material");
            resolve_material.setArg(0, b_prims);
            resolve_material.setArg(1, static_cast<cl_uint>(count));
            resolve_material.setArg(2, b_tris);
            resolve_material.setArg(3, b_mats);
            resolve_material.setArg(4, constants);
            resolve_material.setArg(5, b_gbuf);
            resolve_material.setArg(6, static_cast<cl_uint>(stride));
            rt_.queue().enqueueNDRangeKernel(resolve_material, cl::NullRange, cl::NDRange(stride),
                                             cl::NullRange);
            shade_gbuffer(b_gbuf, stride, pack_lights(scene), scene.specular, b_out);
            rt_.queue().enqueueReadBuffer(b_out, CL_TRUE, 0, out_host.size() * sizeof(float),
                                          out_host.data());
            if (want_aov) {
                gbuf_host.resize(gbuf_floats);
                rt_.queue().enqueueReadBuffer(b_gbuf, CL_TRUE, 0, gbuf_host.size() * sizeof(float),
                                              gbuf_host.data());
            }
        }
    } catch (const cl::Error& e) {
        throw ClError(e.what(), e.err());
    }

    // Scatter back into the image; background where nothing is hit.
    for (size_t p = 0; p < pixels; ++p)
        for (int c = 0; c < 3; ++c) img.rgb[p * 3 + c] = scene.background[c];
    fill_environment_background(scene, img);  // visible environment lights, where uncovered
    for (size_t i = 0; i < count; ++i)
        for (int c = 0; c < 3; ++c) img.rgb[size_t(pixel_ids[i]) * 3 + c] = out_host[c * stride + i];

    if (want_aov) {
        img.P.assign(pixels * 3, 0.0f);
        img.N.assign(pixels * 3, 0.0f);
        img.Ka.assign(pixels * 3, 0.0f);
        img.Kd.assign(pixels * 3, 0.0f);
        img.Ks.assign(pixels * 3, 0.0f);
        img.Ns.assign(pixels, 0.0f);
        img.primid.assign(pixels, -1);
        auto plane = [&](int p, size_t i) { return gbuf_host[size_t(p) * stride + i]; };
        for (size_t i = 0; i < count; ++i) {
            size_t px = pixel_ids[i];
            for (int c = 0; c < 3; ++c) {
                img.P[px * 3 + c] = plane(CLS_PLANE_PX + c, i);
                img.N[px * 3 + c] = plane(CLS_PLANE_NX + c, i);
                img.Ka[px * 3 + c] = plane(CLS_PLANE_KAR + c, i);
                img.Kd[px * 3 + c] = plane(CLS_PLANE_KDR + c, i);
                img.Ks[px * 3 + c] = plane(CLS_PLANE_KSR + c, i);
            }
            img.Ns[px] = plane(CLS_PLANE_NS, i);
            img.primid[px] = static_cast<std::int32_t>(prims[i]);
        }
    }
    img.shade_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    return img;
}

}  // namespace clshade
