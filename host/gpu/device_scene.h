// clshade — a scene on the device, uploaded once and reused by every frame and pass of it
// (batch camera paths, validate's two kernel passes): positions, normals, the triangle records
// (CLS_TRI_*), materials, the scene constants and the packed lights.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "host/gpu/cl_runtime.h"
#include "host/gpu/gpu_types.h"
#include "host/gpu/light_culling.h"
#include "host/gpu/lights.h"
#include "loaders/scene.h"

namespace clshade {

// The light records on the device: one buffer and count a type of CLS_LIGHT_TYPES, and, for a
// type with some bounded record (a point or spot light with a range), the host's grid of their
// spheres that the frame's light culling queries (host/gpu/light_culling.h; null: never culled).
// A type with a grid has its records in the grid's order (LightGrid::order), whether the frame
// culls or not; the others in PackedLights' order.
struct DeviceLights {
#define CLS_DEVICE_LIGHT_FIELDS(name, Record) \
    cl::Buffer name;                          \
    cl_uint name##_count = 0;
    CLS_LIGHT_TYPES(CLS_DEVICE_LIGHT_FIELDS)
#undef CLS_DEVICE_LIGHT_FIELDS
    std::array<std::shared_ptr<const LightGrid>, kLightTypeCount> grids;
    bool cullable() const;                  // some type has a grid
    cl::Buffer shadow_maps, shadow_texels;  // kernels/shadow.h
    cl_uint shadow_map_count = 0;
    size_t bytes = 0;
    double grid_ms = 0;  // building the grids
};
// `spare_texels`: a previous upload's shadow_texels, written over when it is large enough
// (a frame loop's maps reuse one device buffer; its kernels must have finished with it).
DeviceLights upload_lights(ClRuntime& rt, const PackedLights& lights,
                           const cl::Buffer* spare_texels = nullptr);

// CLS_TRI_UINTS uints a triangle, in scene order.
std::vector<cl_uint> pack_triangles(const Scene& scene);
std::vector<ClsMaterial> pack_materials(const Scene& scene);

// The scene's texture maps as kernels/texture.cl reads them (CLS_MAP_*, CLS_TEX_*, CLS_LEVEL_*):
// CLS_MAP_SLOTS map records a material, one texture record each, one level record a level, and
// every level's texels (RGBA) one after the other.
struct PackedTextures {
    std::vector<float> maps;
    std::vector<cl_uint> textures, levels;
    std::vector<cl_float4> texels;
};
PackedTextures pack_textures(const Scene& scene);
// The SPEC §1 camera for a width × height frame, with its double-precision residuals.
ClsCamera pack_camera(const Camera& camera, int width, int height);

class DeviceScene {
public:
    DeviceScene(ClRuntime& rt, const Scene& scene);

    cl::Buffer positions, normals, triangles, materials;
    // Texture coordinates (2 floats each) and the packed maps (PackedTextures).
    cl::Buffer texcoords, maps, textures, levels, texels;
    cl_uint texture_filter = CLS_FILTER_TRILINEAR;
    ClsSceneConstants constants{};
    DeviceLights lights;
    size_t bytes = 0;      // uploaded, lights included
    double upload_ms = 0;  // packing and upload
};

}  // namespace clshade
