#include "host/validate/approximations.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace clshade {

std::vector<ApproximationUse> approximations_in(const Scene& scene) {
    std::vector<ApproximationUse> out;
    for (const Light& l : scene.lights)
        if (const auto* e = l.as<EnvironmentLight>(); e && e->approximated()) {
            const bool seen = std::any_of(out.begin(), out.end(), [](const ApproximationUse& u) {
                return u.kind == "environment";
            });
            if (!seen) out.push_back({"environment", e->method});
        }
    // Shadow maps (SPEC §3.5): the reference's lookup against its exact visibility.
    for (const Light& l : scene.lights)
        if (l.shadowed()) {
            out.push_back({"shadows", "shadow-map"});
            break;
        }
    // Area lights: "ltc" or "sampled" (SPEC §3.4), both against the exact integral; a scene with
    // both methods reports "ltc+sampled".
    std::string area;
    for (const Light& l : scene.lights)
        if (const auto* a = l.as<AreaLight>(); a && a->approximated()) {
            if (area.empty())
                area = a->method;
            else if (area != a->method && area.find(a->method) == std::string::npos)
                area = area < a->method ? area + "+" + a->method : a->method + "+" + area;
        }
    if (!area.empty()) out.push_back({"area", area});
    return out;
}

Scene exact_scene(const Scene& scene) {
    Scene s = scene;
    for (Light& l : s.lights)
        if (auto* e = l.as<EnvironmentLight>()) {
            e->method = "exact";
            e->median_cut.reset();
            e->shadow.enabled = false;  // SPEC §3.5: an exact environment is not shadowed
        } else if (auto* a = l.as<AreaLight>()) {
            a->method = "exact";  // the reference's adaptive quadrature (reference/lights/area.cpp)
        }
    return s;
}

namespace {

template <class A, class E>
nlohmann::json errors(const A& approx, const E& exact, const ShadedImage& mat) {
    if (approx.width != exact.width || approx.height != exact.height || mat.width != exact.width ||
        mat.height != exact.height || !mat.has_aov())
        throw std::logic_error("approximation_errors: images differ in size or lack AOVs");
    const size_t pixels = static_cast<size_t>(exact.width) * exact.height;
    double max_e = 0;
    for (size_t p = 0; p < pixels; ++p)
        if (exact.covered[p])
            for (int c = 0; c < 3; ++c)
                max_e = std::max(max_e, std::abs(double(exact.rgb[p * 3 + c])));
    const double floor = 1e-3 * max_e;
    struct Bucket {
        const char* name;
        std::vector<double> rel;
    };
    std::vector<Bucket> buckets = {
        {"all", {}}, {"Ns<10", {}}, {"10<=Ns<100", {}}, {"Ns>=100", {}}, {"diffuse_dominated", {}}};
    for (size_t p = 0; p < pixels; ++p) {
        if (!exact.covered[p]) continue;
        double rel = 0;
        for (int c = 0; c < 3; ++c) {
            const double e = exact.rgb[p * 3 + c], a = approx.rgb[p * 3 + c];
            const double denom = std::max(std::abs(e), floor);
            rel = std::max(rel, denom > 0 ? std::abs(a - e) / denom : (a == e ? 0.0 : INFINITY));
        }
        const float Ns = mat.Ns[p];
        buckets[0].rel.push_back(rel);
        buckets[Ns < 10 ? 1 : Ns < 100 ? 2 : 3].rel.push_back(rel);
        const double ks = mat.Ks[p * 3] + mat.Ks[p * 3 + 1] + mat.Ks[p * 3 + 2];
        const double kd = mat.Kd[p * 3] + mat.Kd[p * 3 + 1] + mat.Kd[p * 3 + 2];
        if (ks <= 0.1 * kd) buckets[4].rel.push_back(rel);
    }
    auto summary = [](std::vector<double>& rel) {
        nlohmann::json j = {{"pixels", rel.size()}};
        if (rel.empty()) return j;
        double sum = 0;
        for (double r : rel) sum += r;
        const size_t k =
            std::min(rel.size() - 1, static_cast<size_t>(std::ceil(0.99 * rel.size())) - 1);
        std::nth_element(rel.begin(), rel.begin() + static_cast<std::ptrdiff_t>(k), rel.end());
        j["mean_rel_err"] = sum / static_cast<double>(rel.size());
        j["p99_rel_err"] = rel[k];
        return j;
    };
    nlohmann::json out = summary(buckets[0].rel);
    nlohmann::json by = nlohmann::json::object();
    for (size_t b = 1; b < buckets.size(); ++b) by[buckets[b].name] = summary(buckets[b].rel);
    out["by_material"] = by;
    return out;
}

}  // namespace

nlohmann::json approximation_errors(const reference::Image& approx, const reference::Image& exact,
                                    const ShadedImage& materials) {
    return errors(approx, exact, materials);
}

nlohmann::json approximation_errors(const ShadedImage& approx, const ShadedImage& exact,
                                    const ShadedImage& materials) {
    return errors(approx, exact, materials);
}

}  // namespace clshade
