// clshade-bench — raster/<triangles>: the visibility buffer alone at 1920×1080 for a UV sphere of
// about 10k, 100k and 1M triangles (tests/support/meshes.h make_sphere_scene); items = pixels.
// raster: clshade's rasterizer (host/raster.cpp), all cores. peer_embree: Embree's coherent
// 16-ray packets (host/raster_embree.h), all cores, BVH built before the timed loop (build_ms).
// Each is checked against the other: the same triangle at ≥ 99.9% of the pixels either covers.
#include "bench/bench_common.h"
#include "host/raster/raster.h"
#include "host/raster/raster_embree.h"
#include "tests/support/meshes.h"

namespace clshade::bench {
namespace {

constexpr int kWidth = 1920, kHeight = 1080;

std::string agreement(const VisibilityBuffer& a, const VisibilityBuffer& b) {
    size_t either = 0, same = 0;
    for (size_t p = 0; p < a.prim.size(); ++p) {
        if (a.prim[p] == VisibilityBuffer::kMiss && b.prim[p] == VisibilityBuffer::kMiss) continue;
        ++either;
        same += a.prim[p] == b.prim[p];
    }
    if (either < a.prim.size() / 50) return "the sphere covers under 2% of the image";
    double share = double(same) / double(either);
    if (share >= 0.999) return "";
    return "rasterizer and Embree agree at only " + std::to_string(100 * share) + "% of pixels";
}

struct RasterData {
    Scene scene;
    CameraFrame frame;
    std::unique_ptr<EmbreeCaster> embree;
};

std::shared_ptr<RasterData> make_data(int triangles) {
    auto d = std::make_shared<RasterData>();
    d->scene = meshes::make_sphere_scene(triangles, kWidth, kHeight);
    d->frame = make_camera_frame(d->scene.camera);
    d->embree = std::make_unique<EmbreeCaster>(d->scene);
    return d;
}

const bool registered = [] {
    const std::pair<const char*, int> cases[] = {
        {"raster/10k", 10000}, {"raster/100k", 100000}, {"raster/1M", 1000000}};
    for (const auto& [name, triangles] : cases) {
        const int tris = triangles;
        register_checked(name, "raster", [tris] {
            auto d = make_data(tris);
            auto impl = std::make_shared<CheckedImpl>();
            impl->run = [d] {
                VisibilityBuffer vis = rasterize(d->scene, d->frame);
                benchmark::DoNotOptimize(vis.prim.data());
            };
            impl->check = [d] {
                return agreement(rasterize(d->scene, d->frame), d->embree->trace(d->frame));
            };
            impl->items = double(kWidth) * kHeight;
            impl->counters = {{"triangles", double(d->scene.triangles.size())}};
            return impl;
        });
        register_checked(name, "peer_embree", [tris] {
            auto d = make_data(tris);
            auto impl = std::make_shared<CheckedImpl>();
            impl->run = [d] {
                VisibilityBuffer vis = d->embree->trace(d->frame);
                benchmark::DoNotOptimize(vis.prim.data());
            };
            impl->check = [d] {
                return agreement(d->embree->trace(d->frame), rasterize(d->scene, d->frame));
            };
            impl->items = double(kWidth) * kHeight;
            impl->counters = {{"triangles", double(d->scene.triangles.size())},
                              {"build_ms", d->embree->build_ms()}};
            return impl;
        });
    }
    return true;
}();

}  // namespace
}  // namespace clshade::bench
