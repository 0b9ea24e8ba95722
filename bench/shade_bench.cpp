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
        {"point/1", {1, 0, 0}},        {"point/16", {16, 0, 0}},
        {"point/256", {256, 0, 0}},    {"point/4096", {4096, 0, 0}},
        {"spot/256", {0, 256, 0}},     {"directional/256", {0, 0, 256}},
        {"mixed/256", {86, 85, 85}},   {"phong-mixed/256", {86, 85, 85}},
    };
    unsigned seed = 1;
    for (const Spec& s : specs) {
        std::string name = s.name;
        LightMix mix = s.mix;
        SpecularModel model = name.rfind("phong", 0) == 0 ? SpecularModel::Phong
                                                         : SpecularModel::BlinnPhong;
        unsigned case_seed = seed++;
        register_shade_case(name, [=] { return make_shade_case(name, kPixels, mix, model, case_seed); });
    }
    return true;
}();

}  // namespace
}  // namespace clshade::bench
