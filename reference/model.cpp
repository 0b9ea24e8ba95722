// clshade — the reference's terms of SPEC §3.2 (reference/model.h), double precision.
#include "reference/model.h"

#include <algorithm>
#include <cmath>

namespace clshade::reference {

namespace {

// Terms of SPEC §3.2. NoL = N·vL, NoH = N·vH, RoV = vR·V.

// Lambert: Kd · max(0, N·vL) (SPEC §3.2).
glm::dvec3 diffuse_term(const glm::dvec3& Kd, double NoL) { return Kd * std::max(0.0, NoL); }

// Blinn-Phong: S = max(0, N·vH)^Ns, vH = normalize(vL + V); S = 0 whenever N·vL <= 0 (SPEC §3.2).
double specular_blinn_phong(const glm::dvec3& N, const glm::dvec3& vL, const glm::dvec3& V,
                            double Ns) {
    if (glm::dot(N, vL) <= 0.0) return 0.0;
    const glm::dvec3 h = vL + V;
    const double h_len = glm::length(h);
    if (!(h_len > 0.0)) return 0.0;
    const double NoH = glm::dot(N, h / h_len);
    if (NoH <= 0.0) return 0.0;  // max(0, ·)^Ns with a zero base is 0, even for Ns = 0
    return std::pow(NoH, Ns);
}

// Phong: S = max(0, vR·V)^Ns, vR = 2(N·vL)N − vL; S = 0 whenever N·vL <= 0 (SPEC §3.2).
double specular_phong(const glm::dvec3& N, const glm::dvec3& vL, const glm::dvec3& V, double Ns) {
    const double NoL = glm::dot(N, vL);
    if (NoL <= 0.0) return 0.0;
    const glm::dvec3 vR = 2.0 * NoL * N - vL;
    const double RoV = glm::dot(vR, V);
    if (RoV <= 0.0) return 0.0;  // max(0, ·)^Ns with a zero base is 0, even for Ns = 0
    return std::pow(RoV, Ns);
}

// contribution = E ∘ (Kd · max(0, N·vL) + Ks · S) (SPEC §3.2). Ks is already 0 for illum 1.
}  // namespace

glm::dvec3 light_contribution(const SurfacePoint& s, const Shading& sh, const glm::dvec3& vL,
                              const glm::dvec3& E) {
    const glm::dvec3& Ks = sh.Ks;
    const SpecularModel model = sh.model;
    const double NoL = glm::dot(s.N, vL);
    if (NoL <= 0.0) return glm::dvec3(0.0);  // both terms vanish (S = 0 whenever N·vL <= 0)
    const double S = model == SpecularModel::Phong ? specular_phong(s.N, vL, s.V, s.Ns)
                                                   : specular_blinn_phong(s.N, vL, s.V, s.Ns);
    return E * (diffuse_term(s.Kd, NoL) + Ks * S);
}

double specular_lobe(const SurfacePoint& s, SpecularModel model, const glm::dvec3& vL) {
    return model == SpecularModel::Phong ? specular_phong(s.N, vL, s.V, s.Ns)
                                         : specular_blinn_phong(s.N, vL, s.V, s.Ns);
}

// Range window (glTF 2.0 KHR_lights_punctual, "Range Property"): max(min(1 − (d/range)⁴, 1), 0);
// range <= 0 means no window (SPEC §3.2).
double range_window(double d, double range) {
    if (!(range > 0.0)) return 1.0;
    const double r = d / range;
    return std::max(std::min(1.0 - r * r * r * r, 1.0), 0.0);
}

}  // namespace clshade::reference
