// clshade-bench — frame/<example>: the whole path of `clshade render` for each examples/*.json at
// 1920×1080, rasterizer + resolve + shade (items = pixels; the scene uploaded once, as render and
// batch do), checked against the reference on every 8th row of the frame. Impls:
//   kernel           the frame kernel (resolve and shade fused, no G-buffer in memory)
//   kernel_unfused   the G-buffer path (resolve kernels, then shade), the same bits
//   peer_omp         the same rasterizer, then resolve + shade in OpenMP C++ (bench/peer_omp.h,
//                    peer_omp_frame); scenes with unshadowed point, spot and directional lights
//                    and untextured materials only
// A scene with shadows is timed as render shades it: its maps rasterized each frame
// (shadow_maps_ms) and looked up. frame/showroom-local is the showroom with every light's
// shadows off (local illumination), which the peer shades too.
//   reference        reference::shade alone, one thread, every 8th row
// kernel and kernel_unfused report where the frame's time went (counters, ms a frame, averaged
// over the timed runs): raster_ms, resolve_ms, shade_ms, transfer_ms, host_ms.
#include <algorithm>
#include <filesystem>

#include "bench/bench_common.h"
#include "common/timer.h"
#include "host/gpu/device_scene.h"
#include "host/raster/raster.h"
#include "host/raster/shadow_maps.h"
#include "host/validate/metrics.h"
#include "host/validate/report.h"
#include "loaders/scene_loader.h"
#include "reference/reference.h"

namespace clshade::bench {
namespace {

constexpr int kWidth = 1920, kHeight = 1080;
// The reference is slow (one thread, double precision, every environment texel a light): its
// check and its timing use every kRowStep-th row of the frame, other pixels marked as misses.
constexpr int kRowStep = 8;

VisibilityBuffer every_kth_row(VisibilityBuffer vis, int k) {
    for (int y = 0; y < vis.height; ++y)
        if (y % k != 0)
            std::fill(vis.prim.begin() + size_t(y) * vis.width,
                      vis.prim.begin() + size_t(y + 1) * vis.width, VisibilityBuffer::kMiss);
    return vis;
}

// `local`: every light's shadows off (local illumination), for a like-for-like frame peer.
std::shared_ptr<Scene> load(const std::string& path, bool local = false) {
    SceneLoadOptions opts;
    opts.width = kWidth;
    opts.height = kHeight;
    auto scene = std::make_shared<Scene>(load_scene(path, opts));
    if (local)
        for (Light& l : scene->lights)
            if (const ShadowSettings* s = l.shadow_settings())
                const_cast<ShadowSettings*>(s)->enabled = false;  // the light's own settings
    return scene;
}

std::string check_kernel(const Scene& scene, KernelShader& sh) {
    VisibilityBuffer vis = every_kth_row(rasterize(scene), kRowStep);
    ShadedImage k = sh.shade(scene, vis);  // with the scene's shadow maps, as render does
    // The reference looks the same maps up (SPEC §3.5, as `clshade validate` does).
    const ShadowMaps maps = build_shadow_maps(scene);
    reference::Shadowing look_up;
    if (scene_has_shadows(scene)) {
        look_up.mode = reference::Shadowing::Mode::Maps;
        look_up.maps = &maps;
    }
    ValidationMetrics m = compare_images(k, reference::shade(scene, vis, 0, look_up), 1e-3);
    return m.pass ? std::string()
                  : "disagrees with the reference: max rel " + std::to_string(m.max_rel_err) +
                        " at [" + std::to_string(m.worst_x) + ", " + std::to_string(m.worst_y) +
                        "], " + std::to_string(m.failing_pixels) + " failing pixels";
}

// kernel or kernel_unfused: the scene uploaded once; each run rasterizes and shades the frame.
std::shared_ptr<CheckedImpl> make_kernel_impl(const std::string& path, bool local, double pixels,
                                              KernelShader& sh) {
    auto scene = load(path, local);
    auto device = std::make_shared<DeviceScene>(runtime(), *scene);
    auto impl = std::make_shared<CheckedImpl>();
    auto sums = std::make_shared<std::vector<double>>(7, 0.0);  // stages, run count, maps
    auto spare = std::make_shared<ShadowMaps>();  // the last run's maps, as FramePipeline keeps
    auto spare_texels = std::make_shared<cl::Buffer>();  // and their device copy
    CheckedImpl* self = impl.get();
    impl->run = [scene, device, sums, spare, spare_texels, self, &sh] {
        Stopwatch clock;
        VisibilityBuffer vis = rasterize(*scene);
        const double raster_ms = clock.ms();
        // Shadowed lights: the frame's maps are rasterized and uploaded, as render does.
        double maps_ms = 0;
        std::unique_ptr<DeviceLights> shadowed;
        if (scene_has_shadows(*scene)) {
            clock.restart();
            ShadowMaps maps = build_shadow_maps(*scene, {}, spare.get());
            shadowed = std::make_unique<DeviceLights>(
                upload_lights(runtime(), pack_lights(*scene, &maps), spare_texels.get()));
            maps_ms = clock.ms();
            *spare = std::move(maps);
            *spare_texels = shadowed->shadow_texels;
        }
        ImageAccumulator acc(vis.width, vis.height, false);
        const FrameStats st =
            sh.shade_frame(*scene, *device, shadowed ? *shadowed : device->lights, vis, false, acc);
        benchmark::DoNotOptimize(acc.image.rgb.data());
        std::vector<double>& s = *sums;
        s[0] += raster_ms, s[1] += st.resolve_ms, s[2] += st.shade_ms, s[3] += st.transfer_ms;
        s[4] += st.host_ms, s[5] += 1, s[6] += maps_ms;
        const double n = s[5];
        self->counters = {{"triangles", double(scene->triangles.size())},
                          {"lights", double(scene->lights.size())},
                          {"raster_ms", s[0] / n},
                          {"resolve_ms", s[1] / n},
                          {"shade_ms", s[2] / n},
                          {"transfer_ms", s[3] / n},
                          {"host_ms", s[4] / n},
                          {"shadow_maps_ms", s[6] / n}};
    };
    // As `clshade validate` does: the reference evaluates the same approximation (median cut's
    // lights are data), so the kernel is checked against it as the scene stands.
    impl->check = [scene, &sh] { return check_kernel(*scene, sh); };
    impl->items = pixels;
    impl->counters = {{"triangles", double(scene->triangles.size())},
                      {"lights", double(scene->lights.size())}};
    return impl;
}

// The frame peer's view of a scene: doubles for the geometry, the materials as shading uses them.
PeerFrameScene peer_frame_scene(const Scene& scene) {
    PeerFrameScene f;
    const CameraFrame cf = make_camera_frame(scene.camera);
    f.width = cf.width, f.height = cf.height;
    for (int c = 0; c < 3; ++c) {
        f.eye[c] = cf.eye[c], f.forward[c] = cf.forward[c], f.right[c] = cf.right[c];
        f.up[c] = cf.up[c], f.background[c] = scene.background[c];
    }
    f.tan_half_x = cf.tan_half_x, f.tan_half_y = cf.tan_half_y;
    for (const glm::vec3& p : scene.positions)
        for (int c = 0; c < 3; ++c) f.positions.push_back(p[c]);
    for (const glm::vec3& n : scene.normals)
        for (int c = 0; c < 3; ++c) f.normals.push_back(n[c]);
    for (const Triangle& t : scene.triangles) {
        for (int k = 0; k < 3; ++k) f.tris.push_back(t.vertex[k]);
        for (int k = 0; k < 3; ++k) f.tris.push_back(t.normal[k]);
        f.tris.push_back(t.material);
    }
    for (const Material& m : scene.materials) {
        const int illum = m.illum == 0 || m.illum == 1 ? m.illum : 2;
        for (int c = 0; c < 3; ++c) {
            f.kd.push_back(m.Kd[c]);
            f.ks.push_back(illum == 1 ? 0.0f : m.Ks[c]);
            f.base.push_back(m.Ka[c] * scene.ambient[c] + m.Ke[c]);
        }
        f.ns.push_back(m.Ns);
        f.unlit.push_back(illum == 0 ? 1.0f : 0.0f);
    }
    f.lights = peer_lights(scene);
    return f;
}

// The frame peer shades point, spot and directional lights, unshadowed, from untextured
// materials: other scenes have no like-for-like peer.
bool peer_handles(const Scene& scene) {
    if (!scene.textures.empty()) return false;
    for (const Light& l : scene.lights)
        if (l.is<EnvironmentLight>() || l.is<AreaLight>() || l.shadowed()) return false;
    return true;
}

void register_frame(const std::string& name, const std::string& path, bool local = false) {
    const double pixels = double(kWidth) * kHeight;
    register_checked(name, "kernel", [path, local, pixels] {
        return make_kernel_impl(path, local, pixels, shader());
    });
    register_checked(name, "kernel_unfused", [path, local, pixels] {
        return make_kernel_impl(path, local, pixels, unfused_shader());
    });
    if (peer_handles(*load(path, local)))
        register_checked(name, "peer_omp", [path, local, pixels] {
            auto scene = load(path, local);
            auto peer = std::make_shared<PeerFrameScene>(peer_frame_scene(*scene));
            auto impl = std::make_shared<CheckedImpl>();
            impl->run = [scene, peer] {
                VisibilityBuffer vis = rasterize(*scene);
                std::vector<float> rgb(size_t(vis.width) * vis.height * 3);
                peer_omp_frame(*peer, vis.prim.data(), rgb.data());
                benchmark::DoNotOptimize(rgb.data());
            };
            // The peer decides N·vL's sign in float (no double pass near terminators): a pixel
            // within rounding of a terminator may take the other side. Allowed: 1 pixel in 10^4.
            impl->check = [scene, peer] {
                VisibilityBuffer vis = every_kth_row(rasterize(*scene), kRowStep);
                ShadedImage img;
                img.allocate(vis.width, vis.height, false);
                peer_omp_frame(*peer, vis.prim.data(), img.rgb.data());
                for (size_t p = 0; p < vis.prim.size(); ++p)
                    img.covered[p] = vis.prim[p] != VisibilityBuffer::kMiss;
                ValidationMetrics m = compare_images(img, reference::shade(*scene, vis), 1e-3);
                if (double(m.failing_pixels) <= 1e-4 * double(m.covered)) return std::string();
                return "disagrees with the reference: " + std::to_string(m.failing_pixels) +
                       " failing pixels of " + std::to_string(m.covered) + ", max rel " +
                       std::to_string(m.max_rel_err);
            };
            impl->items = pixels;
            return impl;
        });
    // reference: reference::shade alone (the raster is done before), one thread, every
    // kRowStep-th row; items = the pixels of those rows.
    register_checked(name, "reference", [path, local, pixels] {
        auto scene = load(path, local);
        auto vis = std::make_shared<VisibilityBuffer>(every_kth_row(rasterize(*scene), kRowStep));
        auto impl = std::make_shared<CheckedImpl>();
        impl->run = [scene, vis] {
            reference::Image img = reference::shade(*scene, *vis, 1);
            benchmark::DoNotOptimize(img.rgb.data());
        };
        impl->check = [scene, vis] {  // one thread gives what all threads give, bit for bit
            return reference::shade(*scene, *vis, 1).rgb == reference::shade(*scene, *vis).rgb
                       ? std::string()
                       : std::string("reference is not deterministic");
        };
        impl->items = pixels / kRowStep;
        return impl;
    });
}

const bool registered = [] {
    std::vector<std::filesystem::path> scenes;
    std::error_code ec;
    for (const auto& e :
         std::filesystem::directory_iterator(std::string(CLSHADE_SOURCE_DIR) + "/examples", ec))
        // The many-light examples have their own cases (lights_bench.cpp): the reference check
        // here would loop over 100,000 lights at every 8th row.
        if (e.path().extension() == ".json" &&
            e.path().stem().string().rfind("many_lights_", 0) != 0)
            scenes.push_back(e.path());
    std::sort(scenes.begin(), scenes.end());
    for (const auto& p : scenes) register_frame("frame/" + p.stem().string(), p.string());
    // The showroom as issue 9 set its 45 ms goal, before issue 13 gave it shadows: its lights'
    // own terms only, where the frame peer shades it too.
    register_frame("frame/showroom-local",
                   std::string(CLSHADE_SOURCE_DIR) + "/examples/showroom.json", true);
    return true;
}();

}  // namespace
}  // namespace clshade::bench
