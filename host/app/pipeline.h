// clshade — the frame pipeline: load → rasterize → resolve → shade → write → (validate), the one
// path that `render`, `validate` and `batch` all take (their commands only parse options and
// print). A pipeline owns the OpenCL runtime and the shader, and keeps the last scene's device
// copy: frames of one scene (a batch camera path, validate's kernel passes) upload it once.
#pragma once

#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "host/gpu/cl_runtime.h"
#include "host/gpu/device_scene.h"
#include "host/gpu/shader.h"
#include "host/validate/metrics.h"
#include "loaders/image.h"
#include "loaders/image_io.h"
#include "loaders/scene.h"
#include "loaders/visibility.h"
#include "reference/reference.h"

namespace clshade {

struct Rasterized {
    VisibilityBuffer vis;
    double raster_ms = 0;
};

struct ValidateSettings {
    double rel_tol = 1e-3;
    std::string report_dir;  // non-empty: write the report there (host/validate/report.h)
    nlohmann::json context = nlohmann::json::object();  // merged into the JSON first (scene, ...)
};

struct Validation {
    ValidationMetrics metrics;
    // The SPEC §6 object: the metrics, kernel_ms, reference_ms and `approximations` (one object
    // per kind with method, pixels, mean_rel_err, p99_rel_err, by_material).
    nlohmann::json json;
    ShadedImage kernel;  // with AOVs
    reference::Image reference;
};

// The light records a frame shades with: the scene's own, or, when some light casts shadows,
// the same records with their shadow slots and the frame's maps (host/raster/shadow_maps.h).
struct FrameLights {
    const DeviceLights* lights = nullptr;
    ShadowMaps maps;
    DeviceLights shadowed;
};

class FramePipeline {
public:
    explicit FramePipeline(int device_index = -1, ShaderLayout layout = {});

    ClRuntime& runtime() { return *rt_; }
    KernelShader& shader() { return *shader_; }

    static Rasterized rasterize(const Scene& scene);

    // The device copy of the scene identified by `key` (the Scene itself when null; batch passes
    // the cached scene that its camera-path frames are copies of), uploaded on first use and
    // reused while the key stays the same.
    const DeviceScene& device_scene(const Scene& scene, const void* key = nullptr);
    size_t scene_uploads() const { return uploads_; }  // how many times device_scene uploaded

    // Shades the frame and streams it into `output` (written atomically, SPEC §4).
    FrameStats render(const Scene& scene, const VisibilityBuffer& vis, const std::string& output,
                      const WriteOptions& options, const void* key = nullptr);

    // Shades the frame with the kernels (AOVs kept) and with the reference, compares them
    // (SPEC §6), and for each approximation the scene uses reports the reference's approximate
    // image against its exact one. Writes the report when settings.report_dir is set.
    Validation validate(const Scene& scene, const VisibilityBuffer& vis,
                        const ValidateSettings& settings, const void* key = nullptr);

    // The frame's lights: `device`'s, or with shadow maps rasterized for the scene's camera
    // (into the memory of the maps last handed back by recycle(), host and device).
    FrameLights frame_lights(const Scene& scene, const DeviceScene& device);
    // Hands a finished frame's maps back, for the next frame's to reuse.
    void recycle(FrameLights&& used) {
        spare_maps_ = std::move(used.maps);
        if (used.shadowed.shadow_map_count > 0) spare_texels_ = used.shadowed.shadow_texels;
    }

private:
    std::unique_ptr<ClRuntime> rt_;
    std::unique_ptr<KernelShader> shader_;
    const void* device_key_ = nullptr;
    std::unique_ptr<DeviceScene> device_;
    size_t uploads_ = 0;
    ShadowMaps spare_maps_;    // the last frame's shadow maps (frame_lights, recycle)
    cl::Buffer spare_texels_;  // and their device copy
};

}  // namespace clshade
