// clshade-bench — frame_size/<size>/<rgb|aov>: the shading step of one frame of
// examples/showroom.json at 1920×1080, 3840×2160 and 7680×4320, with and without AOVs, into a sink
// that drops the bands (so file encoding is not timed): compaction, resolve, shade, transfers,
// scatter, band by band (host/gpu/shader.h). Items = pixels; the summary's ratio lines say how
// close to linear the cost is in pixel count (issue 8: within 1.3×) and what AOVs cost (≤ 1.5×).
// Checked against the reference on a sparse subset of rows.
#include "bench/bench_common.h"
#include "host/raster/raster.h"
#include "host/validate/metrics.h"
#include "loaders/scene_loader.h"
#include "reference/reference.h"

namespace clshade::bench {
namespace {

// Drops every band, touching one value so the work is not optimised away.
class DiscardSink : public ImageSink {
public:
    void write_band(int, const ShadedImage& band) override {
        benchmark::DoNotOptimize(band.rgb.data());
    }
};

struct Size {
    const char* name;
    int w, h;
};
constexpr Size kSizes[] = {{"1080p", 1920, 1080}, {"4k", 3840, 2160}, {"8k", 7680, 4320}};

void register_size(const Size& size, bool aov) {
    const std::string name = std::string("frame_size/") + size.name + (aov ? "/aov" : "/rgb");
    register_checked(name, "kernel", [size, aov] {
        auto impl = std::make_shared<CheckedImpl>();
        struct State {
            Scene scene;
            VisibilityBuffer vis;
            std::unique_ptr<DeviceScene> device;
        };
        auto s = std::make_shared<State>();
        SceneLoadOptions o;
        o.width = size.w;
        o.height = size.h;
        s->scene = load_scene(std::string(CLSHADE_SOURCE_DIR) + "/examples/showroom.json", o);
        s->vis = rasterize(s->scene);
        s->device = std::make_unique<DeviceScene>(runtime(), s->scene);
        impl->check = [s] {  // every 64th row against the reference (the reference is slow)
            VisibilityBuffer sparse = s->vis;
            for (int y = 0; y < sparse.height; ++y)
                if (y % 64 != 0)
                    std::fill(sparse.prim.begin() + size_t(y) * sparse.width,
                              sparse.prim.begin() + size_t(y + 1) * sparse.width,
                              VisibilityBuffer::kMiss);
            ImageAccumulator acc(sparse.width, sparse.height, false);
            shader().shade_frame(s->scene, *s->device, s->device->lights, sparse, false, acc);
            const ValidationMetrics m =
                compare_images(acc.image, reference::shade(s->scene, sparse), 1e-3);
            return m.pass
                       ? std::string()
                       : "disagrees with the reference: max rel " + std::to_string(m.max_rel_err);
        };
        impl->run = [s, aov] {
            DiscardSink sink;
            shader().shade_frame(s->scene, *s->device, s->device->lights, s->vis, aov, sink);
        };
        impl->items = double(size.w) * size.h;
        return impl;
    });
}

const bool registered = [] {
    for (const Size& s : kSizes) {
        register_size(s, false);
        register_size(s, true);
    }
    // pixels/s at 8K over pixels/s at 1080p: 1 is linear; ≥ 1/1.3 meets issue 8's target.
    register_summary_ratio("8k/1080p pixels per second (linear = 1)", "frame_size/8k/rgb", "kernel",
                           "frame_size/1080p/rgb", "kernel", 1 / 1.3);
    register_summary_ratio("8k aov/rgb pixels per second (aov costs 1/x)", "frame_size/8k/aov",
                           "kernel", "frame_size/8k/rgb", "kernel", 1 / 1.5);
    register_summary_ratio("4k aov/rgb pixels per second", "frame_size/4k/aov", "kernel",
                           "frame_size/4k/rgb", "kernel", 1 / 1.5);
    return true;
}();

}  // namespace
}  // namespace clshade::bench
