// clshade-bench — shading cases: a G-buffer of 1,048,576 random surface points (bench_common.h)
// under point, spot, directional and mixed lights; impls kernel, peer_omp, reference, naive_kernel.
#include "bench/bench_common.h"

namespace clshade::bench {
namespace {

constexpr size_t kPixels = 1u << 20;

const bool registered = [] {
    struct Spec {
        const char* name;
        LightMix mix;
    };
    const Spec specs[] = {
        {"point/1", {1, 0, 0}},      {"point/16", {16, 0, 0}},
        {"point/256", {256, 0, 0}},  {"point/4096", {4096, 0, 0}},
        {"spot/256", {0, 256, 0}},   {"directional/256", {0, 0, 256}},
        {"mixed/256", {86, 85, 85}}, {"phong-mixed/256", {86, 85, 85}},
    };
    unsigned seed = 1;  // case i's seed is i + 1: point/256's is 3, directional/256's 6
    for (const Spec& s : specs) {
        std::string name = s.name;
        LightMix mix = s.mix;
        SpecularModel model =
            name.rfind("phong", 0) == 0 ? SpecularModel::Phong : SpecularModel::BlinnPhong;
        unsigned case_seed = seed++;
        register_shade_case(name,
                            [=] { return make_shade_case(name, kPixels, mix, model, case_seed); });
    }

    // Underflow guards (issue 9): cases whose intermediates would be subnormal without
    // -cl-denorms-are-zero and spec_pow's 2^-64 cut-off. An Intel core takes a microcode assist
    // per subnormal operation (round 1: 5-7x slower), an AMD core hides it; the ratio lines below
    // hold each to the speed of its ordinary twin, so a regression shows on Intel machines, and
    // KernelDenormals.* (tests/) catch it by construction everywhere. Each is its twin's scene
    // (the same seed: the same points and lights) with one change, so the ratio measures that
    // change alone. With seed 1 (until stop 23) the points and lights differed and so did the
    // work: dim measured 0.69-1.20x of point/256 on one Zen 3 from run to run, 1.05x with seed 3.
    constexpr unsigned kPointSeed = 3, kDirectionalSeed = 6;
    register_shade_case("underflow/high-Ns/256", [] {
        // Ns = 1000 everywhere: x^1000 underflows wherever N·H < 0.92, most points.
        ShadeCase c = make_shade_case("underflow/high-Ns/256", kPixels, {256, 0, 0},
                                      SpecularModel::BlinnPhong, kPointSeed);
        for (size_t i = 0; i < c.count; ++i) c.gbuf[size_t(CLS_PLANE_NS) * c.stride + i] = 1000.0f;
        return c;
    });
    register_shade_case("underflow/dim/256", [] {
        // Dim lights: I ~ 1e-30, so E·S and E·max(0, N·vL) fall below 2^-126 for most terms.
        ShadeCase c = make_shade_case("underflow/dim/256", kPixels, {256, 0, 0},
                                      SpecularModel::BlinnPhong, kPointSeed);
        for (Light& l : c.scene.lights) l.as<PointLight>()->intensity *= 1e-30f;
        return c;
    });
    register_shade_case("underflow/dark-sky/256", [] {
        // A dark environment's texels as directional lights: E = L·Δω ~ 1e-36.
        ShadeCase c = make_shade_case("underflow/dark-sky/256", kPixels, {0, 0, 256},
                                      SpecularModel::BlinnPhong, kDirectionalSeed);
        for (Light& l : c.scene.lights) l.as<DirectionalLight>()->radiance *= 1e-36f;
        return c;
    });
    register_summary_ratio("underflow: high-Ns / point (kernel evals/s)", "underflow/high-Ns/256",
                           "kernel", "point/256", "kernel", 0.8);
    register_summary_ratio("underflow: dim / point (kernel evals/s)", "underflow/dim/256", "kernel",
                           "point/256", "kernel", 0.8);
    register_summary_ratio("underflow: dark-sky / directional (kernel evals/s)",
                           "underflow/dark-sky/256", "kernel", "directional/256", "kernel", 0.8);
    register_summary_ratio("underflow: high-Ns / point (peer_omp evals/s)", "underflow/high-Ns/256",
                           "peer_omp", "point/256", "peer_omp", 0.8);
    return true;
}();

}  // namespace
}  // namespace clshade::bench
