#include "host/gpu/device_scene.h"

#include <algorithm>

#include "common/parallel.h"
#include "common/timer.h"
#include "loaders/camera.h"
#include "loaders/texture.h"

namespace clshade {

namespace {

cl::Buffer make_buffer(cl::Context& ctx, size_t bytes, const void* data) {
    // A zero-size buffer is invalid in OpenCL: one float stands in so kernel args stay valid.
    if (bytes == 0) {
        static const float zero = 0;
        return cl::Buffer(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, sizeof zero,
                          const_cast<float*>(&zero));
    }
    return cl::Buffer(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR, bytes, const_cast<void*>(data));
}

template <class T>
cl::Buffer upload(ClRuntime& rt, const std::vector<T>& v, size_t& bytes) {
    bytes += v.size() * sizeof(T);
    return make_buffer(rt.context(), v.size() * sizeof(T), v.data());
}

// A type's records in the order its grid stores them (LightGrid::order), or as they are when
// the type has no grid.
template <class Record>
cl::Buffer upload_records(ClRuntime& rt, const std::vector<Record>& records, const LightGrid* grid,
                          size_t& bytes) {
    if (!grid) return upload(rt, records, bytes);
    std::vector<Record> ordered(records.size());
    for (size_t k = 0; k < ordered.size(); ++k) ordered[k] = records[grid->order()[k]];
    return upload(rt, ordered, bytes);
}

// The frame's shadow texels, every map's in one device buffer at its record's offset, in tiles
// (tile_shadow_texels): written once, from the maps themselves into the mapped buffer (on a CPU
// device its own memory), the rows of tiles split between the cores. A frame's maps are tens of
// MB (the showroom's three: 14 M texels), and each copy of them costs a pass and, in fresh
// memory, its page faults.
cl::Buffer upload_shadow_texels(ClRuntime& rt, const PackedLights& lights, size_t& bytes,
                                const cl::Buffer* spare) {
    const size_t n = lights.shadow_texel_count;
    if (n == 0) return make_buffer(rt.context(), 0, nullptr);
    bytes += n * sizeof(float);
    // A previous frame's buffer that is large enough is written over (its pages are already
    // there: a fresh one of tens of MB costs as much in page faults as the copy itself).
    const bool reuse = spare && (*spare)() && spare->getInfo<CL_MEM_SIZE>() >= n * sizeof(float);
    cl::Buffer buffer = reuse ? *spare
                              : cl::Buffer(rt.context(), CL_MEM_READ_ONLY | CL_MEM_ALLOC_HOST_PTR,
                                           n * sizeof(float));
    cl::CommandQueue& q = rt.queue();
    auto* dst = static_cast<float*>(
        q.enqueueMapBuffer(buffer, CL_TRUE, CL_MAP_WRITE_INVALIDATE_REGION, 0, n * sizeof(float)));
    // Rows of tiles of all maps, counted map after map; each thread takes a range of them.
    std::vector<size_t> first_row{0};
    for (const ShadowMap* m : lights.shadow_texel_sources)
        first_row.push_back(first_row.back() + shadow_tile_rows(*m));
    const size_t rows = first_row.back();
    const int threads = static_cast<int>(std::min<size_t>(size_t(resolve_threads(0)), rows));
    parallel_run(threads, [&](int t) {
        const size_t lo = rows * size_t(t) / size_t(threads),
                     hi = rows * size_t(t + 1) / size_t(threads);
        size_t at = 0;  // the current map's first device texel
        for (size_t k = 0; k < lights.shadow_texel_sources.size(); ++k) {
            const ShadowMap& m = *lights.shadow_texel_sources[k];
            const size_t b = std::max(lo, first_row[k]), e = std::min(hi, first_row[k + 1]);
            if (b < e) tile_shadow_texels(m, b - first_row[k], e - first_row[k], dst + at);
            at += device_shadow_texels(m);
        }
    });
    q.enqueueUnmapMemObject(buffer, dst);
    q.finish();
    return buffer;
}

}  // namespace

namespace {

// The grid of a type's record spheres, or null when none is bounded (records without bounds,
// e.g. a benchmark's hand-made set, reach everywhere).
std::shared_ptr<const LightGrid> grid_of(size_t records, const std::vector<LightBounds>& bounds) {
    std::vector<CullSphere> spheres(records);
    bool any = false;
    for (size_t i = 0; i < records && i < bounds.size(); ++i) {
        spheres[i] = cull_sphere(bounds[i]);
        any = any || spheres[i].kind != CullSphere::Everywhere;
    }
    if (!any) return nullptr;
    return std::make_shared<const LightGrid>(std::move(spheres));
}

}  // namespace

bool DeviceLights::cullable() const {
    for (const auto& g : grids)
        if (g) return true;
    return false;
}

DeviceLights upload_lights(ClRuntime& rt, const PackedLights& lights,
                           const cl::Buffer* spare_texels) {
    DeviceLights d;
    const Stopwatch clock;
#define CLS_GRID(name, Record) \
    d.grids[kLightType_##name] = grid_of(lights.name.size(), lights.name##_bounds);
    CLS_LIGHT_TYPES(CLS_GRID)
#undef CLS_GRID
    d.grid_ms = clock.ms();
    try {
#define CLS_UPLOAD(name, Record)                                                         \
    d.name = upload_records(rt, lights.name, d.grids[kLightType_##name].get(), d.bytes); \
    d.name##_count = static_cast<cl_uint>(lights.name.size());
        CLS_LIGHT_TYPES(CLS_UPLOAD)
#undef CLS_UPLOAD
        d.shadow_maps = upload(rt, lights.shadow_maps, d.bytes);
        d.shadow_map_count = static_cast<cl_uint>(lights.shadow_maps.size());
        d.shadow_texels = upload_shadow_texels(rt, lights, d.bytes, spare_texels);
    } catch (const cl::Error& e) {
        throw ClError(std::string(e.what()) + " (light upload)", e.err());
    }
    return d;
}

std::vector<cl_uint> pack_triangles(const Scene& scene) {
    std::vector<cl_uint> tris(scene.triangles.size() * CLS_TRI_UINTS);
    for (size_t t = 0; t < scene.triangles.size(); ++t) {
        const Triangle& tr = scene.triangles[t];
        cl_uint* rec = &tris[t * CLS_TRI_UINTS];
        const bool no_normal = tr.normal[0] == Triangle::kNoNormal;
        for (int c = 0; c < 3; ++c) {
            rec[CLS_TRI_V0 + c] = tr.vertex[c];
            rec[CLS_TRI_N0 + c] = no_normal ? CLS_TRI_NO_NORMAL : tr.normal[c];
        }
        rec[CLS_TRI_MATERIAL] = tr.material;
        for (int c = 0; c < 3; ++c)
            rec[CLS_TRI_T0 + c] = tr.textured() ? tr.texcoord[c] : CLS_TRI_NO_TEXCOORD;
    }
    return tris;
}

PackedTextures pack_textures(const Scene& scene) {
    PackedTextures p;
    p.maps.assign(scene.materials.size() * CLS_MAP_SLOTS * CLS_MAP_FLOATS, 0.0f);
    for (size_t m = 0; m < scene.materials.size(); ++m) {
        const Material& mat = scene.materials[m];
        const TextureMap* slots[CLS_MAP_SLOTS] = {&mat.map_Ka,  &mat.map_Kd, &mat.map_Ks,
                                                  &mat.map_Ns,  &mat.map_d,  &mat.map_bump,
                                                  &mat.map_norm};
        for (int k = 0; k < CLS_MAP_SLOTS; ++k) {
            const TextureMap& t = *slots[k];
            float* r = &p.maps[(m * CLS_MAP_SLOTS + k) * CLS_MAP_FLOATS];
            r[CLS_MAP_TEXTURE] = t.present() ? static_cast<float>(t.texture) : -1.0f;
            r[CLS_MAP_SU] = t.scale.x;
            r[CLS_MAP_SV] = t.scale.y;
            r[CLS_MAP_OU] = t.offset.x;
            r[CLS_MAP_OV] = t.offset.y;
            r[CLS_MAP_CLAMP] = t.clamp ? 1.0f : 0.0f;
            r[CLS_MAP_BM] = t.bm;
        }
    }
    for (const auto& tex : scene.textures) {
        p.textures.push_back(static_cast<cl_uint>(p.levels.size() / CLS_LEVEL_UINTS));
        p.textures.push_back(static_cast<cl_uint>(tex->levels.size()));
        for (const TextureLevel& l : tex->levels) {
            const cl_uint rec[CLS_LEVEL_UINTS] = {static_cast<cl_uint>(p.texels.size()),
                                                  static_cast<cl_uint>(l.width),
                                                  static_cast<cl_uint>(l.height), 0};
            p.levels.insert(p.levels.end(), rec, rec + CLS_LEVEL_UINTS);
            for (size_t i = 0; i + 3 < l.rgba.size(); i += 4)
                p.texels.push_back(f4(l.rgba[i], l.rgba[i + 1], l.rgba[i + 2], l.rgba[i + 3]));
        }
    }
    return p;
}

std::vector<ClsMaterial> pack_materials(const Scene& scene) {
    std::vector<ClsMaterial> mats;
    mats.reserve(scene.materials.size());
    for (const Material& m : scene.materials) {
        const float illum = m.illum == 0 ? 0.0f : m.illum == 1 ? 1.0f : 2.0f;  // others shade as 2
        mats.push_back({f4(m.Ka.x, m.Ka.y, m.Ka.z, m.Ns), f4(m.Kd.x, m.Kd.y, m.Kd.z, illum),
                        f4(m.Ks.x, m.Ks.y, m.Ks.z, 0), f4(m.Ke.x, m.Ke.y, m.Ke.z, 0)});
    }
    return mats;
}

ClsCamera pack_camera(const Camera& camera, int width, int height) {
    const CameraFrame cf = make_camera_frame(camera);
    ClsCamera cam;
    cam.eye = f4_hi(cf.eye.x, cf.eye.y, cf.eye.z, width);
    cam.forward = f4_hi(cf.forward.x, cf.forward.y, cf.forward.z, height);
    cam.right = f4_hi(cf.right.x, cf.right.y, cf.right.z, cf.tan_half_x);
    cam.up = f4_hi(cf.up.x, cf.up.y, cf.up.z, cf.tan_half_y);
    cam.eye_lo = f4_lo(cf.eye.x, cf.eye.y, cf.eye.z);
    cam.forward_lo = f4_lo(cf.forward.x, cf.forward.y, cf.forward.z);
    cam.right_lo = f4_lo(cf.right.x, cf.right.y, cf.right.z, cf.tan_half_x);
    cam.up_lo = f4_lo(cf.up.x, cf.up.y, cf.up.z, cf.tan_half_y);
    return cam;
}

DeviceScene::DeviceScene(ClRuntime& rt, const Scene& scene) {
    const Stopwatch clock;
    std::vector<float> pos(scene.positions.size() * 3), nrm(scene.normals.size() * 3);
    for (size_t i = 0; i < scene.positions.size(); ++i)
        for (int c = 0; c < 3; ++c) pos[i * 3 + c] = scene.positions[i][c];
    for (size_t i = 0; i < scene.normals.size(); ++i)
        for (int c = 0; c < 3; ++c) nrm[i * 3 + c] = scene.normals[i][c];
    try {
        positions = upload(rt, pos, bytes);
        normals = upload(rt, nrm, bytes);
        triangles = upload(rt, pack_triangles(scene), bytes);
        materials = upload(rt, pack_materials(scene), bytes);
        std::vector<float> uv(scene.texcoords.size() * 2);
        for (size_t i = 0; i < scene.texcoords.size(); ++i)
            for (int c = 0; c < 2; ++c) uv[i * 2 + c] = scene.texcoords[i][c];
        texcoords = upload(rt, uv, bytes);
        const PackedTextures packed = pack_textures(scene);
        maps = upload(rt, packed.maps, bytes);
        textures = upload(rt, packed.textures, bytes);
        levels = upload(rt, packed.levels, bytes);
        texels = upload(rt, packed.texels, bytes);
    } catch (const cl::Error& e) {
        throw ClError(std::string(e.what()) + " (scene upload)", e.err());
    }
    constants.ambient = f4(scene.ambient.x, scene.ambient.y, scene.ambient.z, 0);
    texture_filter = scene.texture_filter == TextureFilter::Anisotropic ? CLS_FILTER_ANISOTROPIC
                                                                        : CLS_FILTER_TRILINEAR;
    lights = upload_lights(rt, pack_lights(scene));
    bytes += lights.bytes;
    upload_ms = clock.ms();
}

}  // namespace clshade
