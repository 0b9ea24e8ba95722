// clshade-bench — texture/<filter>: the frame of examples/textured.json at 1920×1080 (raster +
// resolve + shade, items = pixels) with `trilinear` and `anisotropic` filtering, and texture/none:
// the same scene with every map removed, so the summary's ratio lines give the frame cost of
// textures. `lookups` is the number of map lookups a frame makes (covered pixels × their
// material's colour and scalar maps; an anisotropic lookup is up to 16 trilinear probes): lookups
// per second = lookups × items_per_second / pixels. Checked against the reference on every 8th row.
#include <algorithm>

#include "bench/bench_common.h"
#include "host/raster/raster.h"
#include "host/validate/metrics.h"
#include "loaders/scene_loader.h"
#include "reference/reference.h"

namespace clshade::bench {
namespace {

constexpr int kWidth = 1920, kHeight = 1080, kRowStep = 8;

std::shared_ptr<Scene> textured(const char* filter) {
    SceneLoadOptions o;
    o.width = kWidth;
    o.height = kHeight;
    auto s = std::make_shared<Scene>(
        load_scene(std::string(CLSHADE_SOURCE_DIR) + "/examples/textured.json", o));
    if (std::string(filter) == "anisotropic") s->texture_filter = TextureFilter::Anisotropic;
    if (std::string(filter) == "none")
        for (Material& m : s->materials)
            for (TextureMap* t :
                 {&m.map_Ka, &m.map_Kd, &m.map_Ks, &m.map_Ns, &m.map_d, &m.map_bump, &m.map_norm})
                t->texture = -1;
    return s;
}

double lookups(const Scene& s, const VisibilityBuffer& vis) {
    double n = 0;
    for (std::uint32_t p : vis.prim) {
        if (p == VisibilityBuffer::kMiss || !s.triangles[p].textured()) continue;
        const Material& m = s.materials[s.triangles[p].material];
        n += m.map_Ka.present() + m.map_Kd.present() + m.map_Ks.present() + m.map_Ns.present();
    }
    return n;
}

void register_texture(const char* filter) {
    register_checked(std::string("texture/") + filter, "kernel", [filter] {
        auto scene = textured(filter);
        auto impl = std::make_shared<CheckedImpl>();
        impl->run = [scene] {
            VisibilityBuffer vis = rasterize(*scene);
            ShadedImage img = shader().shade(*scene, vis);
            benchmark::DoNotOptimize(img.rgb.data());
        };
        impl->check = [scene] {
            VisibilityBuffer vis = rasterize(*scene);
            for (int y = 0; y < vis.height; ++y)
                if (y % kRowStep != 0)
                    std::fill(vis.prim.begin() + size_t(y) * vis.width,
                              vis.prim.begin() + size_t(y + 1) * vis.width,
                              VisibilityBuffer::kMiss);
            const ValidationMetrics m =
                compare_images(shader().shade(*scene, vis), reference::shade(*scene, vis), 1e-3);
            return m.pass
                       ? std::string()
                       : "disagrees with the reference: max rel " + std::to_string(m.max_rel_err);
        };
        impl->items = double(kWidth) * kHeight;
        impl->counters = {{"lookups", lookups(*scene, rasterize(*scene))}};
        return impl;
    });
}

const bool registered = [] {
    for (const char* f : {"none", "trilinear", "anisotropic"}) register_texture(f);
    register_summary_ratio("textured frame (trilinear) / the same frame without maps",
                           "texture/trilinear", "kernel", "texture/none", "kernel");
    register_summary_ratio("textured frame (anisotropic) / the same frame without maps",
                           "texture/anisotropic", "kernel", "texture/none", "kernel");
    return true;
}();

}  // namespace
}  // namespace clshade::bench
