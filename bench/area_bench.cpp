// clshade-bench — area lights (issue 12, SPEC §3.4): area/<n>/* and area-sampled/<n>/* over a
// G-buffer of 262,144 random surface points (bench_common.h's make_shade_case, Ns log-uniform in
// [1, 1000], Blinn-Phong) under n rectangular area lights on a shell of radius 2–4 around the
// points, facing them (a quarter two-sided). items_per_second is pixel × light evaluations.
//
//   area/<n>/kernel              KernelShader::shade_gbuffer, method "ltc"
//   area/<n>/peer_omp            bench/peer_omp_area.h: the same LTC evaluation (same table, as
//                                data) in OpenMP C++, atan2f from glibc's libmvec
//   area/<n>/peer_omp_polyatan   the same with a short atan polynomial (Cephes') instead
//   area/<n>/reference           reference::radiance, one thread, on a subset
//   area-sampled/<n>/kernel      the kernel with method "sampled", 16 samples
//
// Counters: flops_per_eval (AreaLight::kernel_flops, counted from kernels/lights/area.h),
// points, cores (threads the kernel and the peer run on: evals/s per core = items/s / cores).
// Every impl is checked against the reference (SPEC §6, rel ≤ 1e-3) before it is timed.
#include <algorithm>
#include <cmath>
#include <random>
#include <thread>

#include <glm/glm.hpp>

#include "bench/bench_common.h"
#include "bench/peer_omp_area.h"
#include "host/gpu/lights.h"
#include "kernels/ltc_table.h"
#include "loaders/lights/light.h"
#include "reference/reference.h"

namespace clshade::bench {
namespace {

constexpr size_t kPixels = 1u << 18;

ShadeCase make_area_case(const std::string& name, int lights, const std::string& method) {
    ShadeCase c = make_shade_case(name, kPixels, {}, SpecularModel::BlinnPhong, 12);
    std::mt19937 rng(1200 + unsigned(lights));
    std::uniform_real_distribution<float> u01(0.0f, 1.0f);
    std::normal_distribution<float> g(0.0f, 1.0f);
    auto unit = [&] {
        for (;;) {
            glm::vec3 v(g(rng), g(rng), g(rng));
            if (glm::length(v) > 1e-3f) return glm::normalize(v);
        }
    };
    for (int i = 0; i < lights; ++i) {
        AreaLight a;
        const glm::vec3 dir = unit();
        const glm::vec3 centre = dir * (2.0f + 2.0f * u01(rng));
        const glm::vec3 n = -dir;  // the emitting side faces the points
        glm::vec3 t = glm::normalize(
            glm::cross(n, std::fabs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0)));
        const glm::vec3 u = t * (0.25f + 0.75f * u01(rng));
        const glm::vec3 v = glm::cross(n, t) * (0.25f + 0.75f * u01(rng));
        // counter-clockwise seen from the emitting side: (u × v) · n > 0
        a.vertices = {centre - u - v, centre + u - v, centre + u + v, centre - u + v};
        a.normal = n;
        a.radiance = glm::vec3(0.5f + 2 * u01(rng), 0.5f + 2 * u01(rng), 0.5f + 2 * u01(rng));
        a.two_sided = i % 4 == 3;
        a.method = method;
        a.samples = 16;
        c.scene.lights.push_back(a);
    }
    return c;
}

double area_flops(const Scene& s) {
    double total = 0;
    for (const Light& l : s.lights) total += l.as<AreaLight>()->kernel_flops();
    return s.lights.empty() ? 0 : total / double(s.lights.size());
}

double cores() { return double(std::max(1u, std::thread::hardware_concurrency())); }

std::vector<PeerAreaLight> peer_area_lights(const Scene& scene) {
    const PackedLights packed = pack_lights(scene);  // the host's packing, as the kernel reads it
    std::vector<PeerAreaLight> out;
    for (const ClsAreaLight& r : packed.area) {
        PeerAreaLight L;
        L.n = int(r.header.s[0]);
        L.two_sided = r.header.s[1] != 0.0f;
        L.nx = r.normal.s[0], L.ny = r.normal.s[1], L.nz = r.normal.s[2], L.offset = r.normal.s[3];
        L.r = r.radiance.s[0], L.g = r.radiance.s[1], L.b = r.radiance.s[2];
        for (int k = 0; k < L.n; ++k)
            L.vx[k] = r.vertex[k].s[0], L.vy[k] = r.vertex[k].s[1], L.vz[k] = r.vertex[k].s[2];
        out.push_back(L);
    }
    return out;
}

void register_area(const std::string& name, int lights, const std::string& method) {
    auto make = std::make_shared<std::shared_ptr<ShadeCase>>();
    auto get = [make, name, lights, method] {
        if (!*make) *make = std::make_shared<ShadeCase>(make_area_case(name, lights, method));
        return *make;
    };
    register_checked(name, "kernel", [get] {
        auto c = get();
        auto impl = std::make_shared<CheckedImpl>();
        struct State {
            cl::Buffer gbuf, out;
            DeviceLights lights;
        };
        auto s = std::make_shared<State>();
        impl->prepare = [c, s] {
            cl::Context& ctx = runtime().context();
            s->gbuf = cl::Buffer(ctx, CL_MEM_READ_ONLY | CL_MEM_COPY_HOST_PTR,
                                 c->gbuf.size() * sizeof(float), c->gbuf.data());
            s->out = cl::Buffer(ctx, CL_MEM_WRITE_ONLY, 3 * c->stride * sizeof(float));
            s->lights = shader().upload(pack_lights(c->scene));
        };
        auto run = [c, s] {
            shader().shade_gbuffer(s->gbuf, c->stride, s->lights, c->scene.specular, s->out);
        };
        impl->check = [c, s, run] {
            run();
            std::vector<float> host(3 * c->stride);
            runtime().queue().enqueueReadBuffer(s->out, CL_TRUE, 0, host.size() * sizeof(float),
                                                host.data());
            return check_against_reference(*c, host, c->stride, subset(*c, 4e6, 4096));
        };
        impl->run = run;
        impl->items = double(c->stride) * double(c->lights());
        impl->counters = {{"flops_per_eval", area_flops(c->scene)},
                          {"points", double(c->stride)},
                          {"cores", cores()}};
        return impl;
    });
    if (method != "ltc") return;
    for (bool poly : {false, true}) {
        register_checked(name, poly ? "peer_omp_polyatan" : "peer_omp", [get, poly] {
            auto c = get();
            auto impl = std::make_shared<CheckedImpl>();
            auto L = std::make_shared<std::vector<PeerAreaLight>>(peer_area_lights(c->scene));
            auto out = std::make_shared<std::vector<float>>(3 * c->stride);
            impl->run = [c, L, out, poly] {
                peer_omp_area_shade(c->gbuf.data(), c->stride, c->stride, *L, cls_ltc_blinn_phong,
                                    out->data(), 0, poly);
            };
            impl->check = [c, out, run = impl->run] {
                run();
                return check_against_reference(*c, *out, c->stride, subset(*c, 4e6, 4096));
            };
            impl->items = double(c->stride) * double(c->lights());
            impl->counters = {{"points", double(c->stride)}, {"cores", cores()}};
            return impl;
        });
    }
    register_checked(name, "reference", [get] {
        auto c = get();
        auto impl = std::make_shared<CheckedImpl>();
        const size_t n = subset(*c, 2e5);
        auto out = std::make_shared<std::vector<double>>();
        impl->run = [c, n, out] { *out = reference_rgb(*c, n, 1); };
        impl->items = double(n) * double(c->lights());
        impl->counters = {{"points", double(n)}, {"cores", 1}};
        return impl;
    });
}

const bool registered = [] {
    for (int n : {1, 4, 16}) {
        const std::string ltc = "area/" + std::to_string(n);
        register_area(ltc, n, "ltc");
        register_area("area-sampled/" + std::to_string(n), n, "sampled");
        register_summary_ratio("area " + std::to_string(n) + ": kernel / peer_omp (evals/s)", ltc,
                               "kernel", ltc, "peer_omp");
        register_summary_ratio("area " + std::to_string(n) + ": kernel / peer_omp_polyatan", ltc,
                               "kernel", ltc, "peer_omp_polyatan");
    }
    return true;
}();

}  // namespace
}  // namespace clshade::bench
