// clshade — area light, the reference's own (SPEC §3.4), double precision. Written from the SPEC
// and docs/area_lights.md, not from the kernel: the clip is Sutherland–Hodgman on a vertex list
// (the kernel clips edge by edge), the edge angle is atan2(|a×b|, a·b) in double, the LTC table
// (kernels/ltc_table.h, data shared with the kernel) is interpolated by this file's own code.
//
//   diffuse   ∫ max(0, N·ω) dω = ½ Σ_e θ_e (N·γ_e) over the polygon clipped to N·ω > 0 (Lambert)
//   "ltc"     ∫ S dω ≈ norm · ∫ D_o(ω_o) dω_o over M⁻¹(polygon clipped to N·ω > 0) clipped
//             to z > 0, = norm · (w · I/π + (1 − w) · Ω/2π), I the clamped-cosine integral and
//             Ω the solid angle of the twice-clipped, transformed polygon; plus k · the diffuse
//             integral above (N's own clamped cosine, untransformed)
//   "sampled" ∫ S dω ≈ Σ_j (A/K) S(ω_j) |n·(X_j − P)| / ‖X_j − P‖³ at the stratum centres X_j
//   "exact"   ∫ S dω by adaptive quadrature over the clipped polygon (validate's exact scene)
#include <algorithm>
#include <cmath>
#include <vector>

#include "common/math.h"
#include "kernels/ltc_table.h"
#include "reference/model.h"

namespace clshade {

namespace {

using Poly = std::vector<glm::dvec3>;

// The part of the polygon (vertices relative to P) where n·x > 0 (Sutherland–Hodgman, one plane
// through the origin). A vertex on the plane counts as outside; the crossing of an edge is where
// n·x = 0 by linear interpolation.
Poly clip_above(const Poly& in, const glm::dvec3& n) {
    Poly out;
    const size_t m = in.size();
    for (size_t i = 0; i < m; ++i) {
        const glm::dvec3 &a = in[i], &b = in[(i + 1) % m];
        const double za = glm::dot(n, a), zb = glm::dot(n, b);
        if (za > 0) out.push_back(a);
        if ((za > 0) != (zb > 0)) out.push_back(a + (b - a) * (za / (za - zb)));
    }
    return out;
}

// ½ Σ θ_e n·γ_e over the closed polygon (relative to P), γ_e = normalize(b × a): the integral of
// n·ω over the polygon's solid angle, positive when the polygon is seen from its emitting side
// (vertices counter-clockwise from there). The caller clips first.
double edge_integral(const Poly& p, const glm::dvec3& n) {
    double sum = 0;
    for (size_t i = 0; i < p.size(); ++i) {
        const glm::dvec3 &a = p[i], &b = p[(i + 1) % p.size()];
        const glm::dvec3 g = glm::cross(b, a);
        const double s = glm::length(g);
        if (!(s > 0)) continue;  // a zero-length edge, or one through P: no solid angle
        const double theta = std::atan2(s, glm::dot(a, b));
        sum += theta * glm::dot(n, g) / s;
    }
    return 0.5 * sum;
}

// The solid angle of the convex polygon p (relative to P, in z ≥ 0 after the clip): its fan
// from p[0], each triangle by Van Oosterom & Strackee's tan(Ω/2) = |a·(b×c)| / (1 + a·b + b·c +
// c·a) on unit vectors, signed so that a polygon counter-clockwise seen from P is positive.
double solid_angle(const Poly& p) {
    double sum = 0;
    const glm::dvec3 a = glm::normalize(p[0]);
    for (size_t i = 1; i + 1 < p.size(); ++i) {
        const glm::dvec3 b = glm::normalize(p[i]), c = glm::normalize(p[i + 1]);
        const double triple = glm::dot(a, glm::cross(c, b));
        sum += 2.0 * std::atan2(triple, 1.0 + glm::dot(a, b) + glm::dot(b, c) + glm::dot(c, a));
    }
    return sum;
}

// The table entry (a, b, c, norm, w, d, k) for Ns and N·V: bilinear in x = log2(1 + Ns) and
// u = sqrt(1 − N·V) over the grid's nodes, clamped to the grid (docs/area_lights.md).
struct LtcEntry {
    double a, b, c, norm, w, d, k;
};
LtcEntry ltc_lookup(SpecularModel model, double Ns, double NoV) {
    const float* table = model == SpecularModel::Phong ? cls_ltc_phong : cls_ltc_blinn_phong;
    const double fx = std::clamp(std::log2(1.0 + std::max(Ns, 0.0)) /
                                     std::log2(1.0 + double(CLS_LTC_NS_MAX)) * (CLS_LTC_NS - 1),
                                 0.0, double(CLS_LTC_NS - 1));
    const double fy = std::clamp(std::sqrt(std::max(0.0, 1.0 - NoV)) * (CLS_LTC_NV - 1), 0.0,
                                 double(CLS_LTC_NV - 1));
    const int i0 = std::min(int(fx), CLS_LTC_NS - 2), j0 = std::min(int(fy), CLS_LTC_NV - 2);
    const double tx = fx - i0, ty = fy - j0;
    double e[7];
    for (int k = 0; k < 7; ++k) {
        auto at = [&](int i, int j) { return double(table[(i * CLS_LTC_NV + j) * 8 + k]); };
        e[k] = (1 - tx) * ((1 - ty) * at(i0, j0) + ty * at(i0, j0 + 1)) +
               tx * ((1 - ty) * at(i0 + 1, j0) + ty * at(i0 + 1, j0 + 1));
    }
    return {e[0], e[1], e[2], e[3], e[4], e[5], e[6]};
}

// The shading frame of the LTC: z = N, x = V's part perpendicular to N (normalised), y = z × x.
// Where V is within 1e-4 of N the lobe is round and any x will do: x ⟂ N from the axis of N's
// smallest component.
void ltc_frame(const glm::dvec3& N, const glm::dvec3& V, glm::dvec3& x, glm::dvec3& y) {
    const glm::dvec3 t = V - N * glm::dot(N, V);
    const double l = glm::length(t);
    if (l > 1e-4) {
        x = t / l;
    } else {
        const glm::dvec3 an = glm::abs(N);
        const glm::dvec3 axis = an.x <= an.y && an.x <= an.z ? glm::dvec3(1, 0, 0)
                                : an.y <= an.z               ? glm::dvec3(0, 1, 0)
                                                             : glm::dvec3(0, 0, 1);
        x = glm::normalize(glm::cross(axis, N));
    }
    y = glm::cross(N, x);
}

// The points of the stratified estimator and their areas (docs/area_lights.md, "sampled"):
// a rectangle's k × k grid of cell centres, k = round(√samples); a polygon's fan triangles
// (v0, v_t+1, v_t+2), each cut into k² similar sub-triangles, k = round(√(samples/(n−2))), at
// the sub-triangles' centroids.
struct Sample {
    glm::dvec3 X;
    double area;
};
std::vector<Sample> stratified_points(const AreaLight& l) {
    std::vector<glm::dvec3> v;
    for (const glm::vec3& p : l.vertices) v.push_back(glm::dvec3(p));
    std::vector<Sample> out;
    if (l.rectangle) {
        const int k = std::max(1, int(std::lround(std::sqrt(double(l.samples)))));
        const glm::dvec3 e1 = v[1] - v[0], e2 = v[3] - v[0];
        const double a = glm::length(glm::cross(e1, e2)) / (double(k) * k);
        for (int i = 0; i < k; ++i)
            for (int j = 0; j < k; ++j)
                out.push_back({v[0] + e1 * ((i + 0.5) / k) + e2 * ((j + 0.5) / k), a});
        return out;
    }
    const int n = int(v.size());
    const int k = std::max(1, int(std::lround(std::sqrt(double(l.samples) / (n - 2)))));
    for (int t = 0; t + 2 < n; ++t) {
        const glm::dvec3 e1 = v[t + 1] - v[0], e2 = v[t + 2] - v[0];
        const double a = 0.5 * glm::length(glm::cross(e1, e2)) / (double(k) * k);
        for (int i = 0; i < k; ++i)
            for (int j = 0; i + j < k; ++j) {
                out.push_back({v[0] + e1 * ((i + 1.0 / 3) / k) + e2 * ((j + 1.0 / 3) / k), a});
                if (i + j + 1 < k)
                    out.push_back({v[0] + e1 * ((i + 2.0 / 3) / k) + e2 * ((j + 2.0 / 3) / k), a});
            }
    }
    return out;
}

// ∫ S(ω) dω over the clipped polygon q (relative to P) in area measure,
// dω = |n·X| / ‖X‖³ dA, by adaptive subdivision of its fan triangles: Radon's 7-point
// degree-5 rule on a triangle against the sum over its four midpoint children, accepted when they
// agree within the tolerance; a triangle wider than the lobe that may hold its peak is always
// split (else a narrow lobe could fall between the points of both estimates).
class Quadrature {
public:
    Quadrature(const reference::SurfacePoint& s, SpecularModel model, const glm::dvec3& n)
        : s_(s), model_(model), n_(n) {
        R_ = 2.0 * glm::dot(s.N, s.V) * s.N - s.V;  // the lobes' peak: V mirrored about N
        lobe_ = s.Ns > 8 ? 1.0 / std::sqrt(s.Ns + 1.0) : 0.0;
    }
    double integrate(const Poly& q, double tol) {
        double sum = 0;
        for (size_t t = 1; t + 1 < q.size(); ++t) {
            const double whole = rule(q[0], q[t], q[t + 1]);
            sum += adapt(q[0], q[t], q[t + 1], whole, tol / double(q.size() - 2), 0);
        }
        return sum;
    }
    long evaluations = 0;

private:
    double f(const glm::dvec3& X) {
        ++evaluations;
        const double d = glm::length(X);
        if (!(d > 0)) return 0.0;
        const glm::dvec3 w = X / d;
        return reference::specular_lobe(s_, model_, w) * std::abs(glm::dot(n_, X)) / (d * d * d);
    }
    double rule(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
        static const double r15 = std::sqrt(15.0);
        static const double p1 = (6 - r15) / 21, q1 = (9 + 2 * r15) / 21, w1 = (155 - r15) / 1200;
        static const double p2 = (6 + r15) / 21, q2 = (9 - 2 * r15) / 21, w2 = (155 + r15) / 1200;
        const double area = 0.5 * glm::length(glm::cross(b - a, c - a));
        if (!(area > 0)) return 0.0;
        auto at = [&](double u, double v, double w) { return f(a * u + b * v + c * w); };
        const double sum = 0.225 * at(1.0 / 3, 1.0 / 3, 1.0 / 3) +
                           w1 * (at(p1, p1, q1) + at(p1, q1, p1) + at(q1, p1, p1)) +
                           w2 * (at(p2, p2, q2) + at(p2, q2, p2) + at(q2, p2, p2));
        return area * sum;
    }
    bool may_hold_peak(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) const {
        if (lobe_ == 0) return false;
        const glm::dvec3 ua = glm::normalize(a), ub = glm::normalize(b), uc = glm::normalize(c);
        const double width = std::acos(std::clamp(
            std::min({glm::dot(ua, ub), glm::dot(ub, uc), glm::dot(ua, uc)}), -1.0, 1.0));
        if (width <= 2 * lobe_) return false;
        const glm::dvec3 centre = glm::normalize(ua + ub + uc);
        const double off = std::acos(std::clamp(glm::dot(centre, R_), -1.0, 1.0));
        return off < width + 8 * lobe_;
    }
    double adapt(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c, double whole,
                 double tol, int depth) {
        const glm::dvec3 ab = 0.5 * (a + b), bc = 0.5 * (b + c), ca = 0.5 * (c + a);
        const double k[4] = {rule(a, ab, ca), rule(ab, b, bc), rule(ca, bc, c), rule(ab, bc, ca)};
        const double sum = k[0] + k[1] + k[2] + k[3];
        const bool forced = depth < 12 && may_hold_peak(a, b, c);
        if (depth >= 16 || (!forced && std::abs(sum - whole) <= tol)) return sum;
        return adapt(a, ab, ca, k[0], tol / 2, depth + 1) +
               adapt(ab, b, bc, k[1], tol / 2, depth + 1) +
               adapt(ca, bc, c, k[2], tol / 2, depth + 1) +
               adapt(ab, bc, ca, k[3], tol / 2, depth + 1);
    }
    const reference::SurfacePoint& s_;
    SpecularModel model_;
    glm::dvec3 n_, R_;
    double lobe_;
};

}  // namespace

// contribution = ∫ L_e ∘ (Kd · max(0, N·ω) + Ks · S(ω)) dω over the directions that reach the
// emitting side (SPEC §3.4).
glm::dvec3 AreaLight::reference_contribution(const reference::SurfacePoint& s,
                                             const reference::Shading& sh) const {
    using namespace reference;
    const glm::dvec3 n(normal);
    Poly rel;
    for (const glm::vec3& p : vertices) rel.push_back(glm::dvec3(p) - s.P);
    // P sees the emitting side when it lies in front of the light's plane (or either side for a
    // two-sided light); in the plane the light is seen edge-on and gives nothing.
    const double side = glm::dot(s.P - glm::dvec3(vertices[0]), n);
    if (!(side > 0) && !(two_sided && side < 0)) return glm::dvec3(0.0);
    const double orient = side > 0 ? 1.0 : -1.0;  // the edge integral's sign seen from P

    const Poly clipped = clip_above(rel, s.N);
    if (clipped.size() < 3) return glm::dvec3(0.0);
    const double diffuse = std::max(0.0, orient * edge_integral(clipped, s.N));

    double specular = 0;
    if (sh.Ks != glm::dvec3(0.0)) {
        if (method == "ltc") {
            const LtcEntry e = ltc_lookup(sh.model, s.Ns, glm::dot(s.N, s.V));
            glm::dvec3 x, y;
            ltc_frame(s.N, s.V, x, y);
            // The polygon already clipped to N's horizon, in the frame, through
            // M⁻¹ = [[a, 0, b], [0, c, 0], [d, 0, 1]], then clipped to the distribution's own
            // horizon (z > 0 there).
            Poly q;
            for (const glm::dvec3& p : clipped) {
                const double lx = glm::dot(x, p), ly = glm::dot(y, p), lz = glm::dot(s.N, p);
                q.push_back({e.a * lx + e.b * lz, e.c * ly, e.d * lx + lz});
            }
            const Poly qc = clip_above(q, glm::dvec3(0, 0, 1));
            // ∫ D = w · (∫ z dω)/π + (1 − w) · Ω/(2π) over the transformed, clipped polygon
            if (qc.size() >= 3) {
                const double D = e.w * edge_integral(qc, glm::dvec3(0, 0, 1)) / kPi +
                                 (1 - e.w) * solid_angle(qc) / (2 * kPi);
                specular = e.norm * std::max(0.0, orient * D);
            }
            // and N's own clamped cosine, untransformed: the diffuse integral above
            specular += e.k * diffuse;
        } else if (method == "sampled") {
            for (const Sample& p : stratified_points(*this)) {
                const glm::dvec3 X = p.X - s.P;
                const double d = glm::length(X);
                if (!(d > 0)) continue;
                specular += p.area * specular_lobe(s, sh.model, X / d) * std::abs(glm::dot(n, X)) /
                            (d * d * d);
            }
        } else {  // "exact"
            Quadrature quad(s, sh.model, n);
            const double coarse = quad.integrate(clipped, 1e300);
            specular = quad.integrate(clipped, 1e-7 * std::abs(coarse) + 1e-14);
        }
    }
    return glm::dvec3(radiance) * (s.Kd * diffuse + sh.Ks * specular);
}

}  // namespace clshade
