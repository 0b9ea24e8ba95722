// clshade — a frame on the device: visibility buffer -> bands of covered points -> resolve ->
// shade -> image bands handed to a sink (loaders/image.h).
//
// The frame is shaded in bands of whole rows, at most band_pixels() pixels each, top to bottom:
// per band the covered pixels are compacted, resolved into the G-buffer, shaded, read back and
// scattered into a band image (background and visible environment where uncovered) that goes to
// the sink. Device buffers are sized for one band and reused, so a frame's working set does not
// grow with its resolution; every pixel's value depends only on that pixel, so the image is the
// same bits whatever the band size.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <memory>
#include <vector>

#include "host/gpu/cl_runtime.h"
#include "host/gpu/device_scene.h"
#include "host/gpu/gpu_types.h"
#include "host/gpu/light_culling.h"
#include "host/gpu/lights.h"
#include "host/gpu/passes.h"
#include "loaders/image.h"
#include "loaders/scene.h"
#include "loaders/visibility.h"

namespace clshade {

// What every program starts with, in order (kernels/ files are concatenated, not #included):
// the shared types, the lane-width helpers, the model's terms and the light types. The frame
// program adds resolve.cl and shade.cl; the benchmarks' naive baseline adds naive.cl.
std::vector<std::string> common_kernel_files();

// How the shade kernel is laid out on the device; 0 = the device's default (16 lanes and
// 8-work-item groups on a CPU, 1 lane and 64-work-item groups elsewhere). Tests force the GPU
// layout on PoCL to check that the same kernels are right with one lane a work-item.
struct ShaderLayout {
    int lanes = 0;     // 1, 4, 8 or 16 (CLS_W)
    size_t local = 0;  // work-group size of the shade kernel
    bool fp64 = true;  // use doubles for the discontinuous decisions where the device has them
    size_t band_pixels = 0;  // pixels a band holds at most (whole rows; at least one row); 0: 2^18
    // true: resolve and shade in one kernel (FramePass), no G-buffer in memory; false: the
    // G-buffer path (ResolvePass then ShadePass), the same bits, kept to measure the difference.
    bool fused = true;
    // SPEC §3.7's culling runs when the culled types (point, spot) hold at least this many
    // records; fewer are cheaper brute force, on the fused path (culling needs the resolved
    // points first, so it takes the G-buffer path). The image is the same bits either way.
    // 0: kDefaultCullMinRecords.
    size_t cull_min_records = 0;
};

// Measured (docs/design.md "Light culling", "When"): on the showroom at 1080p the G-buffer path
// costs ~150 ms more than the fused one, what brute force spends on ~64 lights.
constexpr size_t kDefaultCullMinRecords = 64;

// Where a frame's time went, each number what its name says (wall-clock milliseconds).
struct FrameStats {
    double resolve_ms = 0;   // resolve kernels, enqueue to finish (0 when fused: in shade_ms)
    double shade_ms = 0;     // shade kernel (fused: the frame kernel), enqueue to finish
    double transfer_ms = 0;  // mapping the point lists, colours and AOV planes (no copies)
    double host_ms = 0;      // compaction, scatter, background
    double sink_ms = 0;      // handing bands to the sink (for a file: encoding and writing)
    double cull_ms = 0;      // light culling: P mapped, per-work-item lists built into the device
    double total_ms = 0;     // all of the above
    double shadow_maps_ms = 0;  // rasterizing the frame's shadow maps (not in total_ms)
    double shading_ms() const { return total_ms - sink_ms; }  // the frame without its output
    size_t bands = 0, points = 0;
    bool culled = false;  // the frame used culled light lists (SPEC §3.7)
    // Σ over points of the point and spot records (every culled type's) their loops visited:
    // with culling the lists' lengths, without it every record of those types.
    std::uint64_t light_visits = 0;
    // Points the kernels shaded: `points`, plus, with culling, the copies of a row's last point
    // that fill its last work-item (so that no work-item spans two rows).
    size_t shaded = 0;
    double lights_per_point() const { return shaded ? double(light_visits) / shaded : 0.0; }
};

class KernelShader {
public:
    explicit KernelShader(ClRuntime& runtime, ShaderLayout layout = {});

    // SPEC §3 for every pixel of the visibility buffer, band by band into `sink`. `scene` gives
    // the camera, the background and the visible environment lights; `device` its uploaded
    // geometry and materials, `lights` the light records to shade with (device.lights, or
    // another set, e.g. validate's exact environment).
    FrameStats shade_frame(const Scene& scene, const DeviceScene& device,
                           const DeviceLights& lights, const VisibilityBuffer& vis, bool want_aov,
                           ImageSink& sink);

    // Convenience for tests and benchmarks: uploads the scene (with its shadow maps, when a light
    // casts shadows) and keeps the frame in memory.
    ShadedImage shade(const Scene& scene, const VisibilityBuffer& vis, bool want_aov = false);

    int lanes() const { return lanes_; }
    bool uses_fp64() const { return fp64_; }
    size_t local_size() const { return local_; }
    size_t band_pixels() const { return band_pixels_; }
    bool fused() const { return fused_; }
    size_t cull_min_records() const { return cull_min_records_; }
    // Points are padded to a multiple of this (lanes × work-group size).
    size_t padding() const { return static_cast<size_t>(lanes_) * local_; }

    // Lower level, for benchmarks and tests: shades a G-buffer already on the device (planes of
    // `stride` floats, stride a multiple of padding()) into `out` (3 planes of `stride`).
    void shade_gbuffer(const cl::Buffer& gbuf, size_t stride, const DeviceLights& lights,
                       SpecularModel model, cl::Buffer& out);
    void shade_gbuffer(const cl::Buffer& gbuf, size_t stride, const PackedLights& lights,
                       SpecularModel model, cl::Buffer& out);
    DeviceLights upload(const PackedLights& lights) { return upload_lights(rt_, lights); }

    ClRuntime& runtime() { return rt_; }
    // The frame program (common files + resolve.cl, shade.cl, probe.cl). flush_denormals = false
    // builds it without -cl-denorms-are-zero: for the test that proves the flag matters.
    cl::Program& program(SpecularModel model, bool flush_denormals = true);
    std::string build_options(SpecularModel model, bool flush_denormals = true) const;

private:
    struct Passes {
        std::unique_ptr<ResolvePass> resolve;
        std::unique_ptr<ShadePass> shade;
        std::unique_ptr<FramePass> frame;
    };
    Passes& passes(SpecularModel model);
    void ensure_capacity(size_t points);
    // Builds and uploads the band's light lists from the resolved P planes; returns the visits.
    // Each work-item's image row is in item_rows_ (written by the compaction).
    std::uint64_t cull_band(const DeviceLights& lights, size_t count, size_t stride);

    ClRuntime& rt_;
    int lanes_;
    size_t local_;
    bool fp64_ = false;
    size_t band_pixels_;
    bool fused_ = true;
    size_t cull_min_records_ = kDefaultCullMinRecords;
    std::map<SpecularModel, Passes> passes_;
    // One band's device buffers, grown on demand and reused by every band and frame.
    size_t capacity_ = 0;
    cl::Buffer pixels_, prims_, gbuf_, out_;
    // The band's light lists: host side, and device buffers grown on demand.
    std::array<CulledLists, kLightTypeCount> lists_;
    std::array<size_t, kLightTypeCount> index_capacity_{}, ranges_capacity_{};
    DeviceCulling culling_;
    std::vector<std::uint32_t> item_rows_;  // each work-item's image row
};

}  // namespace clshade
