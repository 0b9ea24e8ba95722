// clshade-bench — environment lights (SPEC §3.3; docs/environment.md "Benchmarks").
//
// env/<W>x<H>: 65,536 random shading points (make_shade_case's points, Blinn-Phong, Ns in
// [1, 1000]) lit by one environment light, Blender's courtyard HDRI reduced to W×H with the
// loader's "resolution" filter. items = points × texels evaluated (texels of non-zero radiance:
// what both the kernel and the reference loop over).
//   kernel     pack_lights → KernelShader::shade_gbuffer (each texel a directional light)
//   peer_omp   append_environment_lights → PeerLights → the peer's OpenMP+simd directional loop
//   reference  reference::radiance with the environment light, one thread, on a subset
// If the HDRI is missing the map is a deterministic synthetic sky and the case is named
// env_synthetic_sky/<W>x<H> instead, so no number is mistaken for the real map's.
//
// frame/env_exact/1024x512 and frame/env_median_cut/1024x512: examples/env_courtyard.json at
// 1920×1080 under the FULL 1024×512 courtyard map (its "resolution" dropped). items = frame
// pixels. median-cut (K = 256) renders the whole frame the way `clshade render` does (rasterize +
// KernelShader::shade, median cut included). Exact would take minutes a frame, so it shades every
// 169th pixel of the frame (covered or not, so the sample stands for the frame's mix of covered
// and background pixels) through the same KernelShader::shade; its pixels/s is the frame's.
// Checks: exact against the reference on 256 of the sampled pixels (SPEC §6, rel ≤ 1e-3);
// median-cut against exact on the sampled pixels, reported as counters (fails above 5% mean).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "bench/bench_common.h"
#include "bench/peer_omp.h"
#include "host/gpu/environment.h"
#include "host/raster/raster.h"
#include "host/validate/approximations.h"
#include "host/validate/metrics.h"
#include "host/validate/report.h"
#include "loaders/environment.h"
#include "loaders/lights/light.h"
#include "loaders/scene_loader.h"
#include "reference/reference.h"

namespace clshade::bench {
namespace {

constexpr const char* kHdri = "/usr/share/blender/datafiles/studiolights/world/courtyard.exr";
constexpr size_t kPoints = 65536;

bool have_hdri() {
    std::error_code ec;
    return std::filesystem::is_regular_file(kHdri, ec);
}

size_t round_up(size_t n, size_t m) { return (n + m - 1) / m * m; }

// A sky for machines without Blender's studio lights: a blue gradient, a warm horizon band and a
// small bright sun; deterministic, no random numbers.
std::shared_ptr<const EnvironmentMap> synthetic_sky(int W, int H) {
    auto m = std::make_shared<EnvironmentMap>();
    m->path = "synthetic sky";
    m->width = m->image_width = W;
    m->height = m->image_height = H;
    m->rgb.resize(size_t(W) * H * 3);
    const double pi = 3.14159265358979323846;
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i) {
            const double theta = pi * (j + 0.5) / H, phi = 2 * pi * ((i + 0.5) / W - 0.5);
            const double up = std::cos(theta), horizon = std::exp(-8 * up * up);
            const double sun =
                std::exp(-200 * ((theta - 0.9) * (theta - 0.9) + (phi - 0.6) * (phi - 0.6)));
            float* t = &m->rgb[(size_t(j) * W + i) * 3];
            t[0] = float(0.3 + 0.5 * horizon + 50 * sun + (up < 0 ? 0.1 : 0));
            t[1] = float(0.45 + 0.3 * horizon + 45 * sun + (up < 0 ? 0.1 : 0));
            t[2] = float(0.8 + 0.1 * horizon + 35 * sun + (up < 0 ? 0.08 : 0));
        }
    return m;
}

Light environment_light(int W, int H) {
    EnvironmentLight l;
    l.image = kHdri;
    l.scale = 0.5f;  // as examples/env_courtyard.json
    l.env_width = W;
    l.env_height = H;
    if (have_hdri()) {
        std::vector<std::string> warnings;
        l.map = load_environment("env_bench", "lights[0]", l, warnings);
    } else {
        l.image = "synthetic sky";
        l.map = synthetic_sky(W, H);
    }
    return l;
}

// The last case made, shared by its three impls (made once per case, like get_case).
std::shared_ptr<const ShadeCase> env_case(const std::string& name, int W, int H) {
    static std::string made;
    static std::shared_ptr<const ShadeCase> c;
    if (made != name || !c) {
        c.reset();
        ShadeCase s = make_shade_case(name, kPoints, LightMix{}, SpecularModel::BlinnPhong, 7);
        s.scene.lights.push_back(environment_light(W, H));
        c = std::make_shared<const ShadeCase>(std::move(s));
        made = name;
    }
    return c;
}

size_t nonzero_texels(const EnvironmentMap& m) {
    size_t n = 0;
    for (size_t t = 0; t < size_t(m.width) * m.height; ++t)
        n += m.rgb[t * 3] != 0.0f || m.rgb[t * 3 + 1] != 0.0f || m.rgb[t * 3 + 2] != 0.0f;
    return n;
}

// Points a slow check or impl runs on: ≈ evals / texels, at least at_least, a multiple of 128.
size_t points_for(const ShadeCase& c, size_t texels, double evals, size_t at_least) {
    size_t n = std::max(at_least, static_cast<size_t>(evals / double(std::max<size_t>(1, texels))));
    return std::min(c.count, round_up(n, 128));
}

void register_env(int W, int H) {
    const std::string name = std::string(have_hdri() ? "env/" : "env_synthetic_sky/") +
                             std::to_string(W) + "x" + std::to_string(H);

    register_checked(name, "kernel", [name, W, H] {
        auto c = env_case(name, W, H);
        auto impl = std::make_shared<CheckedImpl>();
        struct State {
            cl::Buffer gbuf, out;
            DeviceLights lights;
            size_t texels = 0;
            double expand_ms = 0;
        };
        auto s = std::make_shared<State>();
        const size_t texels = nonzero_texels(*c->scene.lights[0].as<EnvironmentLight>()->map);
        impl->prepare = [c, s] {
            cl::Context& ctx = runtime().context();
            s->gbuf =
                cl::Buffer(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                           c->gbuf.size() * sizeof(float), const_cast<float*>(c->gbuf.data()));
            s->out = cl::Buffer(ctx, CL_MEM_WRITE_ONLY, 3 * c->stride * sizeof(float));
            PackedLights packed = pack_lights(c->scene);  // texels -> directionals
            s->texels = packed.directional.size();
            s->lights = shader().upload(packed);
        };
        impl->check = [c, s, texels] {
            if (s->texels != texels)
                return "pack_lights made " + std::to_string(s->texels) + " lights for " +
                       std::to_string(texels) + " non-zero texels";
            shader().shade_gbuffer(s->gbuf, c->stride, s->lights, c->scene.specular, s->out);
            std::vector<float> host(3 * c->stride);
            runtime().queue().enqueueReadBuffer(s->out, CL_TRUE, 0, host.size() * sizeof(float),
                                                host.data());
            return check_against_reference(*c, host, c->stride, points_for(*c, texels, 16e6, 1024));
        };
        impl->run = [c, s] {
            shader().shade_gbuffer(s->gbuf, c->stride, s->lights, c->scene.specular, s->out);
        };
        impl->items = double(c->count) * double(texels);
        impl->counters = {{"points", double(c->count)}, {"texels", double(texels)}};
        return impl;
    });

    register_checked(name, "peer_omp", [name, W, H] {
        auto c = env_case(name, W, H);
        auto impl = std::make_shared<CheckedImpl>();
        // What a user of the peer writes: expand the texels with the environment light's own
        // packing (host/gpu/lights/environment.cpp), then hand them to the peer's
        // directional-light loop.
        auto lights = std::make_shared<PeerLights>();
        PackedLights packed;
        c->scene.lights[0].as<EnvironmentLight>()->pack(packed);
        for (const ClsDirectionalLight& d : packed.directional) {
            lights->dx.push_back(d.to_light.s[0]);
            lights->dy.push_back(d.to_light.s[1]);
            lights->dz.push_back(d.to_light.s[2]);
            lights->dr.push_back(d.radiance.s[0]);
            lights->dg.push_back(d.radiance.s[1]);
            lights->db.push_back(d.radiance.s[2]);
        }
        lights->phong = c->scene.specular == SpecularModel::Phong;
        const size_t texels = packed.directional.size();
        auto out = std::make_shared<std::vector<float>>(3 * c->stride);
        impl->run = [c, lights, out] {
            peer_omp_shade(c->gbuf.data(), c->stride, c->count, *lights, out->data());
        };
        impl->check = [c, out, texels, run = impl->run] {
            run();
            return check_against_reference(*c, *out, c->stride, points_for(*c, texels, 16e6, 1024));
        };
        impl->items = double(c->count) * double(texels);
        impl->counters = {{"points", double(c->count)}, {"texels", double(texels)}};
        return impl;
    });

    register_checked(name, "reference", [name, W, H] {
        auto c = env_case(name, W, H);
        auto impl = std::make_shared<CheckedImpl>();
        const size_t texels = nonzero_texels(*c->scene.lights[0].as<EnvironmentLight>()->map);
        const size_t n = points_for(*c, texels, 4e6, 128);
        impl->run = [c, n] {
            std::vector<double> rgb = reference_rgb(*c, n, 1);  // reference::radiance, one thread
            benchmark::DoNotOptimize(rgb.data());
        };
        impl->check = [c, n] {  // one thread gives what all threads give, bit for bit
            return reference_rgb(*c, n, 1) == reference_rgb(*c, n)
                       ? std::string()
                       : std::string("reference is not deterministic");
        };
        impl->items = double(n) * double(texels);
        impl->counters = {{"points", double(n)}, {"texels", double(texels)}};
        return impl;
    });
}

// ---- frame/env_exact and frame/env_median_cut -------------------------------------------------

constexpr int kFrameW = 1920, kFrameH = 1080;
constexpr size_t kSampleEvery = 169;  // exact shades pixels 0, 169, 338, ... of the frame
constexpr size_t kReferencePixels = 256;

struct EnvFrame {
    Scene exact, fast;
    VisibilityBuffer sample;      // the frame's visibility with every pixel but the sample a miss
    VisibilityBuffer ref_sample;  // the same, kReferencePixels covered pixels of the sample only
    size_t sampled = 0, covered = 0;
};

std::shared_ptr<const EnvFrame> env_frame() {
    static std::shared_ptr<const EnvFrame> made;
    if (made) return made;
    auto f = std::make_shared<EnvFrame>();
    SceneLoadOptions opts;
    opts.width = kFrameW;
    opts.height = kFrameH;
    Scene scene =
        load_scene(std::string(CLSHADE_SOURCE_DIR) + "/examples/env_courtyard.json", opts);
    for (size_t i = 0; i < scene.lights.size(); ++i) {
        EnvironmentLight* l = scene.lights[i].as<EnvironmentLight>();
        if (!l) continue;
        l->env_width = l->env_height = 0;  // the full map: the file's "resolution" dropped
        std::vector<std::string> warnings;
        const std::string place = "lights[" + std::to_string(i) + "]";
        l->load_assets({"examples/env_courtyard.json", place, warnings, nullptr});
    }
    f->fast = scene;
    for (size_t i = 0; i < f->fast.lights.size(); ++i)
        if (EnvironmentLight* l = f->fast.lights[i].as<EnvironmentLight>()) {
            l->method = "median-cut";
            l->median_cut_lights = 256;
            std::vector<std::string> warnings;
            const std::string place = "lights[" + std::to_string(i) + "]";
            l->load_assets({"examples/env_courtyard.json", place, warnings, nullptr});
        }
    // Exact on the sample: the same scene, its environment not drawn as background (the
    // background lookup of the unsampled pixels is not exact's per-pixel cost).
    f->exact = exact_scene(scene);
    for (Light& l : f->exact.lights)
        if (EnvironmentLight* e = l.as<EnvironmentLight>()) e->visible = false;

    VisibilityBuffer vis = rasterize(scene);
    f->sample = vis;
    f->ref_sample = vis;
    size_t ref_left = kReferencePixels;
    const size_t pixels = vis.prim.size();
    const size_t covered_in_sample = [&] {
        size_t n = 0;
        for (size_t p = 0; p < pixels; p += kSampleEvery)
            n += vis.prim[p] != VisibilityBuffer::kMiss;
        return n;
    }();
    const size_t ref_every = std::max<size_t>(1, covered_in_sample / kReferencePixels);
    size_t k = 0;
    for (size_t p = 0; p < pixels; ++p) {
        if (p % kSampleEvery != 0) {
            f->sample.prim[p] = f->ref_sample.prim[p] = VisibilityBuffer::kMiss;
            continue;
        }
        ++f->sampled;
        if (vis.prim[p] == VisibilityBuffer::kMiss) continue;
        ++f->covered;
        if (ref_left > 0 && k++ % ref_every == 0)
            --ref_left;
        else
            f->ref_sample.prim[p] = VisibilityBuffer::kMiss;
    }
    made = f;
    return made;
}

std::string disagreement(const ValidationMetrics& m) {
    char msg[200];
    std::snprintf(msg, sizeof msg,
                  "disagrees with the reference: max rel %.3g at [%d, %d], %zu failing pixels",
                  m.max_rel_err, m.worst_x, m.worst_y, m.failing_pixels);
    return msg;
}

void register_env_frame() {
    const std::string exact_case = "frame/env_exact/1024x512",
                      fast_case = "frame/env_median_cut/1024x512";
    register_checked(exact_case, "kernel", [] {
        auto f = env_frame();
        auto impl = std::make_shared<CheckedImpl>();
        impl->check = [f] {
            ShadedImage k = shader().shade(f->exact, f->ref_sample);
            ValidationMetrics m =
                compare_images(k, reference::shade(f->exact, f->ref_sample), 1e-3);
            return m.pass ? std::string() : disagreement(m);
        };
        impl->run = [f] {
            ShadedImage img = shader().shade(f->exact, f->sample);
            benchmark::DoNotOptimize(img.rgb.data());
        };
        impl->items = double(f->sampled);
        impl->counters = {{"sampled_pixels", double(f->sampled)},
                          {"covered_sampled", double(f->covered)},
                          {"lights", double(pack_lights(f->exact).count())}};
        return impl;
    });
    register_checked(fast_case, "kernel", [] {
        auto f = env_frame();
        auto impl = std::make_shared<CheckedImpl>();
        impl->items = double(kFrameW) * kFrameH;
        impl->counters = {{"lights", double(pack_lights(f->fast).count())}};
        CheckedImpl* self = impl.get();
        impl->check = [f, self] {
            ShadedImage exact = shader().shade(f->exact, f->sample, true);
            ShadedImage fast = shader().shade(f->fast, f->sample);
            nlohmann::json e = approximation_errors(fast, exact, exact);
            const double mean = e.value("mean_rel_err", 0.0);
            self->counters.push_back({"mean_rel_vs_exact", mean});
            self->counters.push_back({"p99_rel_vs_exact", e.value("p99_rel_err", 0.0)});
            self->counters.push_back(
                {"diffuse_mean_rel_vs_exact",
                 e["by_material"]["diffuse_dominated"].value("mean_rel_err", 0.0)});
            if (!(mean <= 0.05)) {
                char msg[160];
                std::snprintf(
                    msg, sizeof msg,
                    "median cut is wildly off exact: mean rel %.3g over %zu sampled pixels", mean,
                    f->covered);
                return std::string(msg);
            }
            return std::string();
        };
        impl->run = [f] {
            VisibilityBuffer vis = rasterize(f->fast);
            ShadedImage img = shader().shade(f->fast, vis);
            benchmark::DoNotOptimize(img.rgb.data());
        };
        return impl;
    });
    register_summary_ratio("median-cut / exact, 1920x1080 frame, full 1024x512 map (pixels/s)",
                           fast_case, "kernel", exact_case, "kernel", 100);
}

const bool registered = [] {
    for (auto [W, H] : {std::pair{64, 32}, std::pair{128, 64}, std::pair{256, 128}})
        register_env(W, H);
    register_env_frame();
    return true;
}();

}  // namespace
}  // namespace clshade::bench
