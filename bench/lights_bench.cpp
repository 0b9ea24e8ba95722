// clshade-bench — lights/<n>/{culled,brute,peer_omp} (issue 11, SPEC §3.7): the many-light
// examples (examples/many_lights_<n>.json, scripts/make_many_lights.py) at 1920×1080, items =
// covered pixels shaded.
//
//   culled    KernelShader::shade_frame with "light_culling": "clustered": resolve, the P read-back
//             and the per-work-item lists (cull_ms, on its own), the shade kernel, transfers
//   culled_lights   the same frames, timed over cull_ms + shade_ms only: the peer's share of work
//   brute     the same with "off" (every pixel × every light) on every k-th row only (k chosen so
//             that a run is ~2·10^9 evaluations); pixels/s stays comparable
//   cull_only the culling pass alone: every culled type's lists for the frame's covered points
//             (P from a kernel frame), in one band, no transfers (cull_ms with less around it)
//   peer_omp  bench/peer_omp_tiled.h: 16×16 tiles with min/max depth (the ISPC deferred example's
//             approach) in OpenMP C++, from the same G-buffer (no resolve: it starts from planes)
//
// Counters: frame_ms (the frame without its output), cull_ms, cull_share (cull_ms / frame_ms),
// shade_ms (the shade kernel), lights_per_pixel (point and spot lights each pixel's loop visited).
// Before timing: culled and brute give the same bits on a subset of rows, culled matches the
// reference on a thin subset, and the peer matches the culled image at rel 1e-3.
#include <algorithm>
#include <cmath>

#include "bench/bench_common.h"
#include "bench/peer_omp_tiled.h"
#include "host/gpu/device_scene.h"
#include "host/gpu/light_culling.h"
#include "host/raster/raster.h"
#include "host/validate/metrics.h"
#include "loaders/camera.h"
#include "loaders/scene_loader.h"
#include "reference/reference.h"

namespace clshade::bench {
namespace {

constexpr int kWidth = 1920, kHeight = 1080;

class DiscardSink : public ImageSink {
public:
    void write_band(int, const ShadedImage& band) override {
        benchmark::DoNotOptimize(band.rgb.data());
    }
};

// Rows y with y % k == k / 2 kept, the others marked as misses.
VisibilityBuffer every_kth_row(VisibilityBuffer vis, int k) {
    for (int y = 0; y < vis.height; ++y)
        if (y % k != k / 2)
            std::fill(vis.prim.begin() + size_t(y) * vis.width,
                      vis.prim.begin() + size_t(y + 1) * vis.width, VisibilityBuffer::kMiss);
    return vis;
}

size_t covered(const VisibilityBuffer& vis) {
    return size_t(std::count_if(vis.prim.begin(), vis.prim.end(),
                                [](std::uint32_t p) { return p != VisibilityBuffer::kMiss; }));
}

// One case alive at a time (the 100k scene is 1.5 M triangles): the scene, its raster and its
// upload, shared by the three impls of a light count.
struct LightsCase {
    std::string name;
    Scene scene;
    VisibilityBuffer vis;
    std::unique_ptr<DeviceScene> device;
    size_t covered = 0;
};

std::shared_ptr<LightsCase> lights_case(const std::string& n) {
    static std::shared_ptr<LightsCase> slot;
    if (slot && slot->name == n) return slot;
    slot.reset();
    auto c = std::make_shared<LightsCase>();
    c->name = n;
    SceneLoadOptions opts;
    opts.width = kWidth;
    opts.height = kHeight;
    c->scene =
        load_scene(std::string(CLSHADE_SOURCE_DIR) + "/examples/many_lights_" + n + ".json", opts);
    c->vis = rasterize(c->scene);
    c->device = std::make_unique<DeviceScene>(runtime(), c->scene);
    c->covered = covered(c->vis);
    slot = c;
    return c;
}

FrameStats frame(LightsCase& c, LightCulling mode, const VisibilityBuffer& vis,
                 ShadedImage* keep = nullptr) {
    c.scene.light_culling = mode;
    FrameStats st;
    if (keep) {
        ImageAccumulator acc(vis.width, vis.height, false);
        st = shader().shade_frame(c.scene, *c.device, c.device->lights, vis, false, acc);
        *keep = std::move(acc.image);
    } else {
        DiscardSink sink;
        st = shader().shade_frame(c.scene, *c.device, c.device->lights, vis, false, sink);
    }
    c.scene.light_culling = LightCulling::Clustered;
    return st;
}

int brute_row_step(size_t lights) {  // ~2·10^9 evaluations a run
    const double rows = 2e9 / (double(kWidth) * double(lights) * 0.6);
    return std::max(1, int(std::lround(kHeight / std::clamp(rows, 1.0, double(kHeight)))));
}

std::string check_culled(LightsCase& c) {
    // Culled and brute force: the same bits, on a subset of rows.
    const VisibilityBuffer sub = every_kth_row(c.vis, brute_row_step(c.scene.lights.size()) * 4);
    ShadedImage a, b;
    frame(c, LightCulling::Clustered, sub, &a);
    frame(c, LightCulling::Off, sub, &b);
    if (a.rgb != b.rgb) return "culled and brute-force images differ";
    // Against the reference on a thin subset (~5·10^7 evaluations).
    const int k = std::max(
        1, int(kHeight / std::max(1.0, 5e7 / (double(kWidth) * double(c.scene.lights.size())))));
    const VisibilityBuffer thin = every_kth_row(c.vis, std::max(k, 1));
    ShadedImage t;
    frame(c, LightCulling::Clustered, thin, &t);
    const ValidationMetrics m = compare_images(t, reference::shade(c.scene, thin), 1e-3);
    return m.pass ? std::string()
                  : "disagrees with the reference: max rel " + std::to_string(m.max_rel_err);
}

void set_frame_counters(CheckedImpl& impl, const FrameStats& st) {
    impl.counters = {{"frame_ms", st.shading_ms()},
                     {"cull_ms", st.cull_ms},
                     {"cull_share", st.shading_ms() > 0 ? st.cull_ms / st.shading_ms() : 0},
                     {"shade_ms", st.shade_ms},
                     {"resolve_ms", st.resolve_ms},
                     {"transfer_ms", st.transfer_ms},
                     {"host_ms", st.host_ms},
                     {"lights_per_pixel", st.lights_per_point()}};
}

// The peer's inputs, from one kernel frame with AOVs: the G-buffer planes of every pixel.
struct PeerInputs {
    std::vector<float> gbuf;
    std::vector<unsigned char> covered;
    PeerCamera cam{};
    PeerLights lights;
    std::vector<PeerSphere> point_spheres, spot_spheres;
    std::vector<float> kernel_rgb;  // the culled kernel frame, RGB interleaved
};

std::shared_ptr<PeerInputs> peer_inputs(LightsCase& c) {
    auto in = std::make_shared<PeerInputs>();
    const Scene& s = c.scene;
    ImageAccumulator acc(c.vis.width, c.vis.height, true);
    shader().shade_frame(s, *c.device, c.device->lights, c.vis, true, acc);
    const ShadedImage& img = acc.image;
    const size_t n = size_t(kWidth) * kHeight;
    in->gbuf.assign(size_t(CLS_PLANE_COUNT) * n, 0.0f);
    in->covered = img.covered;
    in->kernel_rgb = img.rgb;
    const CameraFrame cf = make_camera_frame(s.camera);
    for (size_t p = 0; p < n; ++p) {
        if (!img.covered[p]) continue;
        auto put = [&](int plane, float v) { in->gbuf[size_t(plane) * n + p] = v; };
        const Material& m = s.materials[s.triangles[size_t(img.primid[p])].material];
        const glm::dvec3 P(img.P[3 * p], img.P[3 * p + 1], img.P[3 * p + 2]);
        const glm::dvec3 V = glm::normalize(cf.eye - P);
        for (int k = 0; k < 3; ++k) {
            put(CLS_PLANE_PX + k, img.P[3 * p + k]);
            put(CLS_PLANE_NX + k, img.N[3 * p + k]);
            put(CLS_PLANE_VX + k, float(V[k]));
            put(CLS_PLANE_KDR + k, img.Kd[3 * p + k]);
            put(CLS_PLANE_KSR + k, img.Ks[3 * p + k]);
            put(CLS_PLANE_BASER + k, img.Ka[3 * p + k] * s.ambient[k] + m.Ke[k]);
        }
        put(CLS_PLANE_NS, img.Ns[p]);
        put(CLS_PLANE_UNLIT, m.illum == 0 ? 1.0f : 0.0f);
    }
    PeerCamera& cam = in->cam;
    for (int k = 0; k < 3; ++k) {
        cam.eye[k] = float(cf.eye[k]);
        cam.forward[k] = float(cf.forward[k]);
        cam.right[k] = float(cf.right[k]);
        cam.up[k] = float(cf.up[k]);
    }
    cam.tan_half_x = float(cf.tan_half_x);
    cam.tan_half_y = float(cf.tan_half_y);
    cam.width = kWidth;
    cam.height = kHeight;
    // Lights: the host's packing (peer_lights), spheres from the same bounds as culling.
    in->lights = peer_lights(s);
    const PackedLights packed = pack_lights(s);
    auto sphere = [](const LightBounds& b) {
        const CullSphere cs = cull_sphere(b);
        return cs.kind == CullSphere::Bounded   ? PeerSphere{cs.x, cs.y, cs.z, cs.r}
               : cs.kind == CullSphere::Nowhere ? PeerSphere{0, 0, 0, 0}
                                                : PeerSphere{0, 0, 0, -1};
    };
    for (const LightBounds& b : packed.point_bounds) in->point_spheres.push_back(sphere(b));
    for (const LightBounds& b : packed.spot_bounds) in->spot_spheres.push_back(sphere(b));
    return in;
}

void register_lights(const std::string& n) {
    const std::string name = "lights/" + n;
    register_checked(name, "culled", [n] {
        auto c = lights_case(n);
        auto impl = std::make_shared<CheckedImpl>();
        CheckedImpl* self = impl.get();
        impl->check = [c] { return check_culled(*c); };
        impl->run = [c, self] {
            set_frame_counters(*self, frame(*c, LightCulling::Clustered, c->vis));
        };
        impl->items = double(c->covered);
        return impl;
    });
    // The same culled frames, timed over their light culling and shade kernel only (cull_ms +
    // shade_ms): what the peer does, from a G-buffer it is given (it has no resolve, compaction
    // or transfers), so the like-for-like comparison.
    register_checked(
        name, "culled_lights",
        [n] {
            auto c = lights_case(n);
            auto impl = std::make_shared<CheckedImpl>();
            CheckedImpl* self = impl.get();
            impl->run = [c, self] {
                const FrameStats st = frame(*c, LightCulling::Clustered, c->vis);
                set_frame_counters(*self, st);
                self->timed_seconds = (st.cull_ms + st.shade_ms) / 1000.0;
            };
            impl->items = double(c->covered);
            return impl;
        },
        0, true);
    // The culling pass on its own: every culled type's lists for the whole frame's covered points
    // (P from a kernel frame, each row padded to whole work-items as the frame's compaction
    // does), in one band; no transfers. The same work as cull_ms, with less around it to blur it.
    register_checked(name, "cull_only", [n] {
        auto c = lights_case(n);
        auto in = peer_inputs(*c);
        const size_t lanes = size_t(shader().lanes()), px = size_t(kWidth) * kHeight;
        auto pts = std::make_shared<std::vector<float>>();
        auto rows = std::make_shared<std::vector<std::uint32_t>>();
        std::vector<float> xs, ys, zs;
        for (int y = 0; y < kHeight; ++y) {
            const size_t first = xs.size();
            for (int x = 0; x < kWidth; ++x) {
                const size_t p = size_t(y) * kWidth + size_t(x);
                if (!in->covered[p]) continue;
                xs.push_back(in->gbuf[CLS_PLANE_PX * px + p]);
                ys.push_back(in->gbuf[CLS_PLANE_PY * px + p]);
                zs.push_back(in->gbuf[CLS_PLANE_PZ * px + p]);
            }
            if (xs.size() == first) continue;
            while (xs.size() % lanes != 0)
                xs.push_back(xs.back()), ys.push_back(ys.back()), zs.push_back(zs.back());
            rows->resize(xs.size() / lanes, std::uint32_t(y));
        }
        const size_t count = xs.size();
        pts->reserve(3 * count);
        pts->insert(pts->end(), xs.begin(), xs.end());
        pts->insert(pts->end(), ys.begin(), ys.end());
        pts->insert(pts->end(), zs.begin(), zs.end());
        auto lists = std::make_shared<std::array<CulledLists, kLightTypeCount>>();
        // The lists go to memory kept from one run to the next, as the frame's go to its
        // device buffers.
        auto index = std::make_shared<std::array<std::vector<std::uint32_t>, kLightTypeCount>>();
        auto impl = std::make_shared<CheckedImpl>();
        CheckedImpl* self = impl.get();
        impl->run = [c, pts, rows, lists, index, lanes, count, self] {
            double entries = 0, visits = 0;
            for (int t = 0; t < kLightTypeCount; ++t) {
                const LightGrid* grid = c->device->lights.grids[t].get();
                if (!grid) continue;
                CulledLists& l = (*lists)[size_t(t)];
                std::vector<std::uint32_t>& dst = (*index)[size_t(t)];
                size_t total = 0;
                build_culled_lists(*grid, pts->data(), pts->data() + count, pts->data() + 2 * count,
                                   count, lanes, count / lanes, l, 0, rows->data(),
                                   [&dst, &total](size_t entries_needed) {
                                       if (dst.size() < entries_needed) dst.resize(entries_needed);
                                       total = entries_needed;
                                       return dst.data();
                                   });
                benchmark::DoNotOptimize(dst.data());
                entries += double(total);
                visits += double(l.visits);
            }
            self->counters = {{"list_entries", entries},
                              {"lights_per_pixel", visits / double(c->covered)}};
        };
        impl->items = double(c->covered);
        return impl;
    });
    register_checked(name, "brute", [n] {
        auto c = lights_case(n);
        auto sub = std::make_shared<VisibilityBuffer>(
            every_kth_row(c->vis, brute_row_step(c->scene.lights.size())));
        auto impl = std::make_shared<CheckedImpl>();
        CheckedImpl* self = impl.get();
        impl->run = [c, sub, self] {
            const FrameStats st = frame(*c, LightCulling::Off, *sub);
            set_frame_counters(*self, st);
            // The whole frame at this rate, for the plot.
            self->counters.push_back(
                {"frame_ms_full", st.shading_ms() * double(c->covered) / double(st.points)});
            self->counters.push_back({"row_step", double(brute_row_step(c->scene.lights.size()))});
        };
        impl->items = double(covered(*sub));
        return impl;
    });
    register_checked(name, "peer_omp", [n] {
        auto c = lights_case(n);
        auto in = peer_inputs(*c);
        auto out = std::make_shared<std::vector<float>>(3 * size_t(kWidth) * kHeight);
        auto impl = std::make_shared<CheckedImpl>();
        CheckedImpl* self = impl.get();
        auto run_once = [in, out](PeerTiledStats* st) {
            peer_omp_tiled_shade(in->gbuf.data(), in->covered.data(), in->cam, in->lights,
                                 in->point_spheres, in->spot_spheres, out->data(), st);
        };
        impl->check = [in, out, run_once] {
            run_once(nullptr);
            const size_t px = size_t(kWidth) * kHeight;
            double max_r = 0, worst = 0;
            for (size_t p = 0; p < px; ++p)
                if (in->covered[p])
                    for (int k = 0; k < 3; ++k)
                        max_r = std::max(max_r, double(in->kernel_rgb[3 * p + k]));
            for (size_t p = 0; p < px; ++p)
                if (in->covered[p])
                    for (int k = 0; k < 3; ++k) {
                        const double r = in->kernel_rgb[3 * p + k], v = (*out)[k * px + p];
                        worst = std::max(worst,
                                         std::fabs(v - r) / std::max(std::fabs(r), 1e-3 * max_r));
                    }
            return worst <= 1e-3
                       ? std::string()
                       : "disagrees with the culled kernel: max rel " + std::to_string(worst);
        };
        impl->run = [c, self, run_once] {
            PeerTiledStats st;
            run_once(&st);
            const double frame_ms = st.cull_ms + st.shade_ms;
            self->counters = {{"frame_ms", frame_ms},
                              {"cull_ms", st.cull_ms},
                              {"cull_share", frame_ms > 0 ? st.cull_ms / frame_ms : 0},
                              {"shade_ms", st.shade_ms},
                              {"lights_per_pixel", st.light_visits / double(c->covered)}};
        };
        impl->items = double(c->covered);
        return impl;
    });
}

const bool registered = [] {
    for (const char* n : {"1k", "10k", "100k"}) register_lights(n);
    for (const char* n : {"1k", "10k", "100k"}) {
        const std::string name = std::string("lights/") + n;
        register_summary_ratio(std::string("lights ") + n + ": culled / brute (pixels/s)", name,
                               "culled", name, "brute", std::string(n) == "10k" ? 20 : 0);
        // Like for like (both from a G-buffer: culling + shading), and the whole frame, whose
        // resolve, compaction and transfers the peer does not do.
        register_summary_ratio(
            std::string("lights ") + n +
                ": culled cull+shade / peer_omp (pixels/s, both from a G-buffer)",
            name, "culled_lights", name, "peer_omp", 1.3);
        register_summary_ratio(std::string("lights ") + n +
                                   ": culled whole frame / peer_omp (pixels/s; the peer has no "
                                   "resolve)",
                               name, "culled", name, "peer_omp");
    }
    return true;
}();

}  // namespace
}  // namespace clshade::bench
