// clshade-bench — frame/<example>: the whole path of `clshade render` for each examples/*.json at
// 1920×1080, rasterizer + resolve + shade (items = pixels), checked against the reference on
// every 8th row of the frame.
#include <algorithm>
#include <filesystem>

#include "bench/bench_common.h"
#include "host/raster/raster.h"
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

std::shared_ptr<Scene> load(const std::string& path) {
    SceneLoadOptions opts;
    opts.width = kWidth;
    opts.height = kHeight;
    return std::make_shared<Scene>(load_scene(path, opts));
}

void register_frame(const std::string& name, const std::string& path) {
    const double pixels = double(kWidth) * kHeight;
    register_checked(name, "kernel", [path, pixels] {
        auto scene = load(path);
        auto impl = std::make_shared<CheckedImpl>();
        impl->run = [scene] {
            VisibilityBuffer vis = rasterize(*scene);
            ShadedImage img = shader().shade(*scene, vis);
            benchmark::DoNotOptimize(img.rgb.data());
        };
        // As `clshade validate` does: the reference evaluates the same approximation (median
        // cut's lights are data), so the kernel is checked against it as the scene stands.
        impl->check = [scene] {
            VisibilityBuffer vis = every_kth_row(rasterize(*scene), kRowStep);
            ShadedImage k = shader().shade(*scene, vis);
            ValidationMetrics m = compare_images(k, reference::shade(*scene, vis), 1e-3);
            return m.pass ? std::string()
                          : "disagrees with the reference: max rel " +
                                std::to_string(m.max_rel_err) + " at [" +
                                std::to_string(m.worst_x) + ", " + std::to_string(m.worst_y) +
                                "], " + std::to_string(m.failing_pixels) + " failing pixels";
        };
        impl->items = pixels;
        impl->counters = {{"triangles", double(scene->triangles.size())},
                          {"lights", double(scene->lights.size())}};
        return impl;
    });
    // reference: reference::shade alone (the raster is done before), one thread, every
    // kRowStep-th row; items = the pixels of those rows.
    register_checked(name, "reference", [path, pixels] {
        auto scene = load(path);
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
    return true;
}();

}  // namespace
}  // namespace clshade::bench
