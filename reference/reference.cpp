// clshade — the scalar reference shader (SPEC §1, §3.1, §3.2), double precision.
//
// Written from SPEC.md alone (§3.3's environment light too: its own texel → ω and Δω) and deliberately plain: one function per light type and per term,
// each citing where its formula comes from. It shares no code with kernels/ or host/ (not even
// the camera): a shared bug would pass every validation, so the two sides are derived apart.
//
// Choices where SPEC is silent (documented here and in the report to the kernel side):
//   - Camera `up` parallel to the view direction: the hint is replaced by +Z (or +X if the view is
//     along Z), so the basis is still right-handed and finite.
//   - A point/spot light exactly at P (d = 0) contributes nothing (vL is undefined there).
//   - A zero light direction (spot D, directional direction) contributes nothing. The loader
//     rejects these as bad input (SPEC §2); this only keeps the reference NaN-free.
//   - S = 0 whenever its base max(0, ·) is 0, even for Ns = 0 (so 0^0 never yields 1).
//   - A pixel whose ray misses its triangle by a rounding margin (the rasterizer snaps vertices
//     to 1/4096 pixel, so at grazing angles a covered centre's exact ray can pass just outside)
//     uses the ray's intersection with the triangle's plane, barycentrics unclamped: P stays on
//     the pixel's ray and N extends linearly. A ray parallel to the plane (|cos| < 1e-6), a hit
//     behind the eye, or a degenerate triangle uses the centroid. (docs/design.md, "Surface
//     point"; the kernels follow the same convention.)
#include "common/math.h"
#include "common/parallel.h"
#include "reference/reference.h"

#include "loaders/environment.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace clshade::reference {
namespace {


glm::dvec3 d3(const glm::vec3& v) { return glm::dvec3(v); }

// ---------------------------------------------------------------------------------------------
// Camera ray (SPEC §1): pinhole, vertical field of view fov_y_deg, aspect width/height, pixel
// (0,0) top-left with y down, ray through the pixel centre (x+0.5, y+0.5), right-handed world,
// `up` a hint (only its component perpendicular to the view direction matters).
struct Ray {
    glm::dvec3 origin;
    glm::dvec3 dir;  // unit
};

Ray camera_ray(const Camera& cam, int x, int y) {
    const glm::dvec3 eye = d3(cam.position);
    const glm::dvec3 forward = glm::normalize(d3(cam.look_at) - eye);
    glm::dvec3 right = glm::cross(forward, d3(cam.up));
    if (glm::length(right) < 1e-12) {
        // SPEC is silent on an up hint parallel to the view: pick another hint (see file header).
        const glm::dvec3 alt = std::abs(forward.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(1, 0, 0);
        right = glm::cross(forward, alt);
    }
    right = glm::normalize(right);
    const glm::dvec3 up = glm::cross(right, forward);  // unit: right ⟂ forward, both unit

    const double tan_half = std::tan(radians(cam.fov_y_deg) * 0.5);
    const double aspect = static_cast<double>(cam.width) / static_cast<double>(cam.height);
    // Normalised device coordinates of the pixel centre: sx in [-1, 1] left to right, sy in
    // [-1, 1] bottom to top (image y grows down, so it is negated).
    const double sx = 2.0 * (x + 0.5) / cam.width - 1.0;
    const double sy = 1.0 - 2.0 * (y + 0.5) / cam.height;
    const glm::dvec3 dir = forward + (sx * aspect * tan_half) * right + (sy * tan_half) * up;
    return {eye, glm::normalize(dir)};
}

// ---------------------------------------------------------------------------------------------
// Ray–triangle intersection (Möller & Trumbore 1997), returning barycentrics (b0, b1, b2) of the
// hit with P = b0·p0 + b1·p1 + b2·p2. The triangle is known to be the visible one (the visibility
// buffer says so), so a rounding-margin miss still yields the plane intersection.

glm::dvec3 hit_barycentrics(const Ray& ray, const glm::dvec3& p0, const glm::dvec3& p1,
                            const glm::dvec3& p2) {
    const glm::dvec3 centroid_b(1.0 / 3.0, 1.0 / 3.0, 1.0 / 3.0);
    const glm::dvec3 e1 = p1 - p0, e2 = p2 - p0;
    const glm::dvec3 n = glm::cross(e1, e2);
    const double n_len = glm::length(n);
    const double scale = std::max({glm::length(e1), glm::length(e2), 1e-300});
    if (!(n_len > 1e-14 * scale * scale)) return centroid_b;  // degenerate triangle

    const glm::dvec3 pvec = glm::cross(ray.dir, e2);
    const double det = glm::dot(e1, pvec);
    // Ray parallel to the plane (|cos| between ray and normal below 1e-6): no usable plane hit.
    if (!(std::abs(det) > 1e-6 * n_len)) return centroid_b;
    const double inv_det = 1.0 / det;
    const glm::dvec3 tvec = ray.origin - p0;
    const double u = glm::dot(tvec, pvec) * inv_det;
    const glm::dvec3 qvec = glm::cross(tvec, e1);
    const double v = glm::dot(ray.dir, qvec) * inv_det;
    const double t = glm::dot(e2, qvec) * inv_det;
    if (!std::isfinite(u) || !std::isfinite(v) || !std::isfinite(t) || !(t > 0.0))
        return centroid_b;
    // Inside, or a rounding-margin miss: the plane intersection, barycentrics as they are.
    return {1.0 - u - v, u, v};
}

// ---------------------------------------------------------------------------------------------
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
glm::dvec3 light_contribution(const SurfacePoint& s, const glm::dvec3& Ks, SpecularModel model,
                              const glm::dvec3& vL, const glm::dvec3& E) {
    const double NoL = glm::dot(s.N, vL);
    if (NoL <= 0.0) return glm::dvec3(0.0);  // both terms vanish (S = 0 whenever N·vL <= 0)
    const double S = model == SpecularModel::Phong ? specular_phong(s.N, vL, s.V, s.Ns)
                                                   : specular_blinn_phong(s.N, vL, s.V, s.Ns);
    return E * (diffuse_term(s.Kd, NoL) + Ks * S);
}

// Range window (glTF 2.0 KHR_lights_punctual, "Range Property"): max(min(1 − (d/range)⁴, 1), 0);
// range <= 0 means no window (SPEC §3.2).
double range_window(double d, double range) {
    if (!(range > 0.0)) return 1.0;
    const double r = d / range;
    return std::max(std::min(1.0 - r * r * r * r, 1.0), 0.0);
}

// Spot falloff (pbrt-v3 SpotLight::Falloff, as SPEC §3.2 restates it): 0 if cosθ < cosT, 1 if
// cosθ >= cosF, else δ⁴ with δ = (cosθ − cosT)/(cosF − cosT).
double spot_falloff(double cos_theta, double total_width_deg, double falloff_start_deg) {
    const double cosT = std::cos(radians(total_width_deg));
    const double cosF = std::cos(radians(falloff_start_deg));
    if (cos_theta < cosT) return 0.0;
    if (cos_theta >= cosF) return 1.0;  // also covers cosF == cosT (no division by zero)
    const double delta = (cos_theta - cosT) / (cosF - cosT);
    return (delta * delta) * (delta * delta);
}

// Point light (SPEC §3.2): d = ‖P_L − P‖, vL = (P_L − P)/d, E = I/d² (times the range window).
glm::dvec3 point_light(const SurfacePoint& s, const Light& l, const glm::dvec3& Ks,
                       SpecularModel model) {
    const glm::dvec3 to_light = d3(l.position) - s.P;
    const double d = glm::length(to_light);
    if (!(d > 0.0)) return glm::dvec3(0.0);
    const glm::dvec3 vL = to_light / d;
    const glm::dvec3 E = d3(l.intensity) / (d * d) * range_window(d, l.range);
    return light_contribution(s, Ks, model, vL, E);
}

// Spot light (SPEC §3.2): as point, times falloff(cosθ) with cosθ = (−vL)·normalize(D).
glm::dvec3 spot_light(const SurfacePoint& s, const Light& l, const glm::dvec3& Ks,
                      SpecularModel model) {
    const glm::dvec3 to_light = d3(l.position) - s.P;
    const double d = glm::length(to_light);
    const double d_len = glm::length(d3(l.direction));
    if (!(d > 0.0) || !(d_len > 0.0)) return glm::dvec3(0.0);
    const glm::dvec3 vL = to_light / d;
    const double cos_theta = glm::dot(-vL, d3(l.direction) / d_len);
    const double falloff = spot_falloff(cos_theta, l.total_width_deg, l.falloff_start_deg);
    const glm::dvec3 E = d3(l.intensity) / (d * d) * range_window(d, l.range) * falloff;
    return light_contribution(s, Ks, model, vL, E);
}

// Directional light (SPEC §3.2): vL = −normalize(direction), E = radiance (stored in intensity).
glm::dvec3 directional_light(const SurfacePoint& s, const Light& l, const glm::dvec3& Ks,
                             SpecularModel model) {
    const double d_len = glm::length(d3(l.direction));
    if (!(d_len > 0.0)) return glm::dvec3(0.0);
    const glm::dvec3 vL = -d3(l.direction) / d_len;
    return light_contribution(s, Ks, model, vL, d3(l.intensity));
}

// ---------------------------------------------------------------------------------------------
// Environment light (SPEC §3.3): every texel (i, j) of the W × H latitude-longitude map is a
// directional light toward ω with E = scale · L_texel · Δω, where u = (i+0.5)/W, v = (j+0.5)/H,
// θ = π·v, φ = 2π·(u − 0.5) + rotation, ω = (sinθ·sinφ, cosθ, −sinθ·cosφ),
// Δω = (2π/W)·(π/H)·sinθ. A texel of zero radiance contributes exactly 0 and is skipped.
glm::dvec3 environment_light(const SurfacePoint& s, const Light& l, const glm::dvec3& Ks,
                             SpecularModel model) {
    if (!l.environment)
        throw std::invalid_argument("reference: environment light without a loaded map");
    const EnvironmentMap& map = *l.environment;
    const int W = map.width, H = map.height;
    const double rotation = radians(l.rotation_deg);
    // sinφ and cosφ depend on the column only: computed once a call, not once a texel.
    std::vector<double> sin_phi(W), cos_phi(W);
    for (int i = 0; i < W; ++i) {
        const double phi = 2.0 * kPi * ((i + 0.5) / W - 0.5) + rotation;
        sin_phi[i] = std::sin(phi);
        cos_phi[i] = std::cos(phi);
    }
    glm::dvec3 sum(0.0);
    for (int j = 0; j < H; ++j) {
        const double theta = kPi * (j + 0.5) / H;
        const double sin_theta = std::sin(theta), cos_theta = std::cos(theta);
        const double d_omega = (2.0 * kPi / W) * (kPi / H) * sin_theta;
        for (int i = 0; i < W; ++i) {
            const float* L = map.texel(i, j);
            if (L[0] == 0.0f && L[1] == 0.0f && L[2] == 0.0f) continue;
            const glm::dvec3 omega(sin_theta * sin_phi[i], cos_theta, -sin_theta * cos_phi[i]);
            const glm::dvec3 E = double(l.scale) * glm::dvec3(L[0], L[1], L[2]) * d_omega;
            sum += light_contribution(s, Ks, model, omega, E);
        }
    }
    return sum;
}

// What a camera ray that hits nothing sees of a visible environment (docs/environment.md): the
// map bilinearly interpolated at the ray's direction d, times scale. Inverting SPEC §3.3's ω:
// θ = acos(d.y), φ = atan2(d.x, −d.z), u = (φ − rotation)/2π + 0.5, v = θ/π. Texel centres sit at
// u = (i+0.5)/W, v = (j+0.5)/H; columns wrap around (longitude), rows clamp at the poles.
glm::dvec3 environment_seen(const Light& l, const glm::dvec3& d) {
    const EnvironmentMap& map = *l.environment;
    const int W = map.width, H = map.height;
    const double theta = std::acos(std::clamp(d.y, -1.0, 1.0));
    const double phi = std::atan2(d.x, -d.z);
    double u = (phi - radians(l.rotation_deg)) / (2.0 * kPi) + 0.5;
    u -= std::floor(u);
    const double v = theta / kPi;
    const double x = u * W - 0.5, y = v * H - 0.5;  // continuous texel coordinates
    const double x0 = std::floor(x), y0 = std::floor(y);
    const double fx = x - x0, fy = y - y0;
    auto col = [&](double c) { return static_cast<int>(((static_cast<long long>(c) % W) + W) % W); };
    auto row = [&](double r) { return static_cast<int>(std::clamp(r, 0.0, H - 1.0)); };
    auto at = [&](int i, int j) {
        const float* t = map.texel(i, j);
        return glm::dvec3(t[0], t[1], t[2]);
    };
    const int i0 = col(x0), i1 = col(x0 + 1), j0 = row(y0), j1 = row(y0 + 1);
    const glm::dvec3 top = (1 - fx) * at(i0, j0) + fx * at(i1, j0);
    const glm::dvec3 bottom = (1 - fx) * at(i0, j1) + fx * at(i1, j1);
    return double(l.scale) * ((1 - fy) * top + fy * bottom);
}

// A pixel that sees no geometry: the sum of the visible environments, else the background.
glm::dvec3 background_seen(const Scene& scene, int x, int y) {
    const glm::dvec3 d = camera_ray(scene.camera, x, y).dir;
    bool any = false;
    glm::dvec3 L(0.0);
    for (const Light& l : scene.lights)
        if (l.type == LightType::Environment && l.visible && l.environment) {
            L += environment_seen(l, d);
            any = true;
        }
    return any ? L : d3(scene.background);
}

}  // namespace

// L = Ka ∘ Ia + Ke + Σ contributions; illum 0: L = Kd; illum 1: Ks taken as 0; any other illum
// as 2 (SPEC §3.2).
glm::dvec3 radiance(const SurfacePoint& s, const Scene& scene) {
    if (s.illum == 0) return s.Kd;
    const glm::dvec3 Ks = s.illum == 1 ? glm::dvec3(0.0) : s.Ks;
    glm::dvec3 L = s.Ka * d3(scene.ambient) + s.Ke;
    for (const Light& l : scene.lights) {
        switch (l.type) {
            case LightType::Point: L += point_light(s, l, Ks, scene.specular); break;
            case LightType::Spot: L += spot_light(s, l, Ks, scene.specular); break;
            case LightType::Directional: L += directional_light(s, l, Ks, scene.specular); break;
            case LightType::Environment: L += environment_light(s, l, Ks, scene.specular); break;
            default:
                throw std::invalid_argument("reference: unknown light type " +
                                            std::to_string(static_cast<int>(l.type)));
        }
    }
    return L;
}

// SPEC §3.1.
SurfacePoint surface_point(const Scene& scene, int x, int y, std::uint32_t prim) {
    if (prim >= scene.triangles.size())
        throw std::out_of_range("reference: triangle index " + std::to_string(prim) +
                                " out of range (scene has " +
                                std::to_string(scene.triangles.size()) + ")");
    const Triangle& tri = scene.triangles[prim];
    glm::dvec3 p[3];
    for (int k = 0; k < 3; ++k) p[k] = d3(scene.positions.at(tri.vertex[k]));

    const Ray ray = camera_ray(scene.camera, x, y);
    const glm::dvec3 b = hit_barycentrics(ray, p[0], p[1], p[2]);

    SurfacePoint s;
    s.P = b[0] * p[0] + b[1] * p[1] + b[2] * p[2];
    glm::dvec3 toward_eye = ray.origin - s.P;
    const double eye_dist = glm::length(toward_eye);
    s.V = eye_dist > 0.0 ? toward_eye / eye_dist : -ray.dir;

    // Interpolated vertex normal, normalised; a face without `vn` uses its geometric normal.
    glm::dvec3 N(0.0);
    const bool has_normals = tri.normal[0] != Triangle::kNoNormal &&
                             tri.normal[1] != Triangle::kNoNormal &&
                             tri.normal[2] != Triangle::kNoNormal;
    if (has_normals) {
        for (int k = 0; k < 3; ++k) N += b[k] * d3(scene.normals.at(tri.normal[k]));
    }
    if (!(glm::length(N) > 1e-12)) N = glm::cross(p[1] - p[0], p[2] - p[0]);  // geometric
    const double n_len = glm::length(N);
    N = (n_len > 0.0 && std::isfinite(n_len)) ? N / n_len : s.V;  // degenerate: face the eye
    if (glm::dot(N, s.V) < 0.0) N = -N;  // two-sided shading
    s.N = N;

    const Material defaults;
    const Material& m = scene.materials.empty() && tri.material == 0
                            ? defaults
                            : scene.materials.at(tri.material);
    s.Ka = d3(m.Ka);
    s.Kd = d3(m.Kd);
    s.Ks = d3(m.Ks);
    s.Ke = d3(m.Ke);
    s.Ns = m.Ns;
    s.illum = m.illum;
    return s;
}

Image shade(const Scene& scene, const VisibilityBuffer& vis, int threads) {
    if (vis.width != scene.camera.width || vis.height != scene.camera.height)
        throw std::invalid_argument(
            "reference: visibility buffer is " + std::to_string(vis.width) + "x" +
            std::to_string(vis.height) + " but the camera is " +
            std::to_string(scene.camera.width) + "x" + std::to_string(scene.camera.height));
    if (vis.prim.size() != static_cast<size_t>(vis.width) * vis.height)
        throw std::invalid_argument("reference: visibility buffer size does not match its extent");

    Image img;
    img.width = vis.width;
    img.height = vis.height;
    img.rgb.assign(static_cast<size_t>(vis.width) * vis.height * 3, 0.0);
    img.covered.assign(static_cast<size_t>(vis.width) * vis.height, 0);

    const glm::dvec3 background = d3(scene.background);
    bool visible_environment = false;
    for (const Light& l : scene.lights)
        visible_environment |= l.type == LightType::Environment && l.visible && l.environment;
    // Every pixel depends only on its own inputs, so any split over threads gives the same bits.
    auto shade_rows = [&](int y0, int y1) {
        for (int y = y0; y < y1; ++y) {
            for (int x = 0; x < vis.width; ++x) {
                const size_t i = static_cast<size_t>(y) * vis.width + x;
                const std::uint32_t prim = vis.prim[i];
                glm::dvec3 L = background;
                if (prim == VisibilityBuffer::kMiss) {
                    if (visible_environment) L = background_seen(scene, x, y);
                } else {
                    L = radiance(surface_point(scene, x, y, prim), scene);
                    img.covered[i] = 1;
                }
                img.rgb[3 * i + 0] = L.r;
                img.rgb[3 * i + 1] = L.g;
                img.rgb[3 * i + 2] = L.b;
            }
        }
    };

    const int n = std::max(1, std::min(resolve_threads(threads), vis.height));
    // Row bands, one a thread; a failure is rethrown lowest band first (deterministic).
    parallel_run(n, [&](int t) {
        shade_rows(static_cast<int>(static_cast<long long>(vis.height) * t / n),
                   static_cast<int>(static_cast<long long>(vis.height) * (t + 1) / n));
    });
    return img;
}

}  // namespace clshade::reference
