// clshade-bench — shadow/<light type>/...: shadow maps (SPEC §3.5, docs/shadows.md).
//
//   shadow/<type>/raster   impl raster: the maps of one light of a ~1M-triangle UV sphere over a
//                          floor, by the host's rasterizer in its depth-only mode, all cores —
//                          spot: a 2048² perspective map; point: a cube map, all six 1024² faces;
//                          directional: a 2048² orthographic map fitted to the view. Each run
//                          gets the previous run's maps as its spare, as a frame loop does
//                          (FramePipeline). items = texels. Checked: the sphere covers ≥ 2% of
//                          the texels.
//   shadow/<type>/shade    impls shadowed and unshadowed: a 1920×1080 frame of that scene under
//                          four lights of the type with and without their maps (the same maps,
//                          built once), side by side; items = pixels (whole frames: resolve,
//                          transfers and scatter included, so the ratio understates the light
//                          loop's own share).
//                          Checked: shadowed frames are never brighter, and darker at ≥ 1% of
//                          the covered pixels (the floor holds the four lights' shadows).
#include <glm/gtc/matrix_transform.hpp>

#include "bench/bench_common.h"
#include "host/gpu/device_scene.h"
#include "host/raster/raster.h"
#include "host/raster/shadow_maps.h"
#include "tests/support/meshes.h"

namespace clshade::bench {
namespace {

constexpr int kWidth = 1920, kHeight = 1080;

// A ~1M-triangle sphere standing on a floor, framed by the camera.
Scene sphere_on_floor(int triangles) {
    Scene s = meshes::make_sphere_scene(triangles, kWidth, kHeight);
    meshes::add_grid(s, 8, 8, {-4, -1, -4}, {8, 0, 0}, {0, 0, 8});
    meshes::update_bounds(s);
    meshes::frame_camera(s, kWidth, kHeight, 40.0f, glm::vec3(0.3f, 0.6f, 1.0f), 1.6f);
    return s;
}

Light light_of(const std::string& type, int k) {
    ShadowSettings st;
    st.enabled = true;
    if (type == "point") st.resolution = 1024;
    const float a = 0.6f + 0.5f * k;
    const glm::vec3 at(2.5f * std::cos(a), 3.0f, 2.5f * std::sin(a));
    if (type == "spot") {
        SpotLight l;
        l.position = at;
        l.direction = glm::normalize(-at);
        l.intensity = glm::vec3(6.0f);
        l.total_width_deg = 40;
        l.falloff_start_deg = 30;
        l.shadow = st;
        return l;
    }
    if (type == "point") {
        PointLight l;
        l.position = at;
        l.intensity = glm::vec3(6.0f);
        l.shadow = st;
        return l;
    }
    DirectionalLight l;
    l.direction = glm::normalize(-at);
    l.radiance = glm::vec3(0.4f);
    l.shadow = st;
    return l;
}

struct ShadeData {
    Scene scene;
    VisibilityBuffer vis;
    ShadowMaps maps;
    std::unique_ptr<KernelShader> shader;
    std::unique_ptr<DeviceScene> device;
    DeviceLights shadowed;
    double shade_ms_sum = 0;
    int runs = 0;
};

const bool registered = [] {
    for (const std::string type : {"spot", "point", "directional"}) {
        const std::string raster_case = "shadow/" + type + "/raster";
        register_checked(raster_case, "raster", [type] {
            auto scene = std::make_shared<Scene>(sphere_on_floor(1000000));
            scene->lights = {light_of(type, 0)};
            auto impl = std::make_shared<CheckedImpl>();
            auto maps = std::make_shared<ShadowMaps>();
            impl->run = [scene, maps] {
                *maps = build_shadow_maps(*scene, {}, maps.get());  // as a frame loop: recycled
                benchmark::DoNotOptimize(maps->per_light[0][0].depth.data());
            };
            impl->check = [scene] {
                const ShadowMaps m = build_shadow_maps(*scene);
                const std::vector<float>& d = m.per_light[0][0].depth;
                size_t covered = 0;
                for (float v : d) covered += v != ShadowMap::kEmpty;
                return covered * 50 >= d.size() ? std::string()
                                                : "the scene covers under 2% of the map";
            };
            const int res = type == "point" ? 1024 : 2048;
            impl->items = double(res) * res * (type == "point" ? 6 : 1);
            impl->counters = {{"triangles", double(scene->triangles.size())},
                              {"resolution", double(res)}};
            return impl;
        });
        const std::string shade_case = "shadow/" + type + "/shade";
        auto data = std::make_shared<std::shared_ptr<ShadeData>>();
        auto make_data = [data, type] {
            if (*data) return *data;
            auto d = std::make_shared<ShadeData>();
            d->scene = sphere_on_floor(1000000);
            for (int k = 0; k < 4; ++k) d->scene.lights.push_back(light_of(type, k));
            d->vis = rasterize(d->scene);
            d->maps = build_shadow_maps(d->scene);
            d->shader = std::make_unique<KernelShader>(runtime());
            d->device = std::make_unique<DeviceScene>(runtime(), d->scene);
            d->shadowed = upload_lights(runtime(), pack_lights(d->scene, &d->maps));
            *data = d;
            return d;
        };
        for (const bool with : {true, false}) {
            register_checked(shade_case, with ? "shadowed" : "unshadowed", [make_data, with] {
                auto d = make_data();
                auto impl = std::make_shared<CheckedImpl>();
                impl->run = [d, with] {
                    ImageAccumulator acc(kWidth, kHeight, false);
                    const FrameStats st = d->shader->shade_frame(
                        d->scene, *d->device, with ? d->shadowed : d->device->lights, d->vis, false,
                        acc);
                    benchmark::DoNotOptimize(st.shade_ms);
                    benchmark::DoNotOptimize(acc.image.rgb.data());
                };
                impl->check = [d] {
                    ImageAccumulator a(kWidth, kHeight, false), b(kWidth, kHeight, false);
                    d->shader->shade_frame(d->scene, *d->device, d->shadowed, d->vis, false, a);
                    d->shader->shade_frame(d->scene, *d->device, d->device->lights, d->vis, false,
                                           b);
                    size_t darker = 0, covered = 0;
                    for (size_t p = 0; p < a.image.covered.size(); ++p) {
                        if (!a.image.covered[p]) continue;
                        ++covered;
                        bool dark = false;
                        for (int k = 0; k < 3; ++k) {
                            const float sa = a.image.rgb[3 * p + k], sb = b.image.rgb[3 * p + k];
                            if (sa > sb * 1.0001f + 1e-6f)
                                return std::string("a shadowed pixel is brighter than unshadowed");
                            dark = dark || sa < 0.99f * sb;
                        }
                        darker += dark;
                    }
                    return darker * 100 >= covered
                               ? std::string()
                               : "shadows darken under 1% of the covered pixels";
                };
                impl->items = double(kWidth) * kHeight;
                impl->counters = {{"lights", 4.0}};
                return impl;
            });
        }
        register_summary_ratio("shadow/" + type + ": shadowed / unshadowed frame (pixels/s)",
                               shade_case, "shadowed", shade_case, "unshadowed", 1.0 / 1.3);
    }
    return true;
}();

}  // namespace
}  // namespace clshade::bench
