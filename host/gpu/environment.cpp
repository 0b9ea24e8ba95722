// clshade — environment lights on the kernel path: texel expansion, median cut, the visible
// background and the fast-vs-exact error block (host/environment.h).
#include "common/math.h"
#include "host/gpu/environment.h"

#include <algorithm>
#include <cmath>
#include <queue>

#include "loaders/camera.h"
#include "host/gpu/shader.h"

namespace clshade {

namespace {


// SPEC §3.3: Δω = (2π/W)(π/H)·sinθ with θ = π(j+0.5)/H.
double texel_solid_angle(int j, int W, int H) {
    return (2.0 * kPi / W) * (kPi / H) * std::sin(kPi * (j + 0.5) / H);
}

// Rec. 709 luminance: the energy median cut balances.
double luminance(const float* L) { return 0.2126 * L[0] + 0.7152 * L[1] + 0.0722 * L[2]; }

ClsDirectionalLight directional(const glm::dvec3& to_light, const glm::dvec3& E) {
    return directional_light(to_light.x, to_light.y, to_light.z, float(E.x), float(E.y),
                             float(E.z));
}

// A median-cut region: texel columns [x0, x1), rows [y0, y1).
struct Region {
    int x0, y0, x1, y1;
    double energy;
};

// Summed-area table of luminance·Δω, (W+1)×(H+1), so that any region's energy is four lookups.
class EnergyTable {
public:
    explicit EnergyTable(const EnvironmentMap& m) : W_(m.width), H_(m.height) {
        sat_.assign(static_cast<size_t>(W_ + 1) * (H_ + 1), 0.0);
        for (int j = 0; j < H_; ++j) {
            const double dw = texel_solid_angle(j, W_, H_);
            double row = 0;
            for (int i = 0; i < W_; ++i) {
                row += luminance(m.texel(i, j)) * dw;
                at(i + 1, j + 1) = at(i + 1, j) + row;
            }
        }
    }
    double energy(int x0, int y0, int x1, int y1) const {
        return at(x1, y1) - at(x0, y1) - at(x1, y0) + at(x0, y0);
    }

private:
    double& at(int x, int y) { return sat_[static_cast<size_t>(y) * (W_ + 1) + x]; }
    double at(int x, int y) const { return sat_[static_cast<size_t>(y) * (W_ + 1) + x]; }
    int W_, H_;
    std::vector<double> sat_;
};

struct ByEnergy {  // the most energetic region first; ties by position, so the cut is deterministic
    bool operator()(const Region& a, const Region& b) const {
        if (a.energy != b.energy) return a.energy < b.energy;
        if (a.y0 != b.y0) return a.y0 > b.y0;
        return a.x0 > b.x0;
    }
};

// Splits r where the cumulative energy along its angularly longer side first reaches half.
// Returns false when r is one texel wide along both sides.
bool split(const Region& r, const EnergyTable& t, int W, int H, Region& a, Region& b) {
    const int w = r.x1 - r.x0, h = r.y1 - r.y0;
    if (w <= 1 && h <= 1) return false;
    const double theta_mid = kPi * 0.5 * (r.y0 + r.y1) / H;
    const double angular_w = w * (2.0 * kPi / W) * std::sin(theta_mid);
    const double angular_h = h * (kPi / H);
    const bool along_x = h <= 1 || (w > 1 && angular_w >= angular_h);
    const int lo = along_x ? r.x0 : r.y0, hi = along_x ? r.x1 : r.y1;
    auto below = [&](int c) {  // the energy of the part before cut c
        return along_x ? t.energy(r.x0, r.y0, c, r.y1) : t.energy(r.x0, r.y0, r.x1, c);
    };
    // The first cut c in (lo, hi) with below(c) >= energy/2 (binary search: below is monotone).
    int first = lo + 1, last = hi - 1;
    while (first < last) {
        const int mid = first + (last - first) / 2;
        if (below(mid) >= 0.5 * r.energy) last = mid;
        else first = mid + 1;
    }
    const int c = first;
    a = r;
    b = r;
    if (along_x) a.x1 = b.x0 = c;
    else a.y1 = b.y0 = c;
    a.energy = t.energy(a.x0, a.y0, a.x1, a.y1);
    b.energy = t.energy(b.x0, b.y0, b.x1, b.y1);
    return true;
}

}  // namespace

glm::dvec3 environment_texel_direction(int i, int j, int W, int H, double rotation) {
    const double theta = kPi * (j + 0.5) / H;
    const double phi = 2.0 * kPi * ((i + 0.5) / W - 0.5) + rotation;
    return {std::sin(theta) * std::sin(phi), std::cos(theta), -std::sin(theta) * std::cos(phi)};
}

std::vector<ClsDirectionalLight> median_cut_lights(const EnvironmentMap& map, double rotation,
                                                   double scale, int K) {
    const int W = map.width, H = map.height;
    const EnergyTable table(map);
    std::priority_queue<Region, std::vector<Region>, ByEnergy> open;
    std::vector<Region> done;  // regions that cannot be split (single texels)
    open.push({0, 0, W, H, table.energy(0, 0, W, H)});
    while (!open.empty() && static_cast<int>(open.size() + done.size()) < K) {
        const Region r = open.top();
        if (!(r.energy > 0)) break;  // only dark regions are left: more cuts add nothing
        open.pop();
        Region a, b;
        if (split(r, table, W, H, a, b)) {
            open.push(a);
            open.push(b);
        } else {
            done.push_back(r);
        }
    }
    while (!open.empty()) {
        done.push_back(open.top());
        open.pop();
    }
    // Each region's light: with P = Σ L·Δω (per channel) and M = Σ lum(L)·Δω·ω (the region's
    // irradiance vector), the light points along M and carries scale·P·|M|/lum(P). For a surface
    // that sees the whole region, Σ lum(L)·Δω·max(0, N·ω) = N·M exactly, so the diffuse term is
    // right to first order; |M|/lum(P) ≤ 1 is the region's concentration (1 for one texel), so
    // the light carries the region's power minus what its spread would lose to the cosine.
    // (Putting all of P at the normalised mean direction instead overestimates every diffuse
    // surface by 1/concentration: ~1% on Blender's courtyard at K = 256.)
    std::vector<ClsDirectionalLight> out;
    for (const Region& r : done) {
        glm::dvec3 P(0.0), M(0.0);
        for (int j = r.y0; j < r.y1; ++j) {
            const double dw = texel_solid_angle(j, W, H);
            for (int i = r.x0; i < r.x1; ++i) {
                const float* L = map.texel(i, j);
                P += glm::dvec3(L[0], L[1], L[2]) * dw;
                M += luminance(L) * dw * environment_texel_direction(i, j, W, H, rotation);
            }
        }
        const double lum_P = 0.2126 * P.x + 0.7152 * P.y + 0.0722 * P.z;
        const double len = glm::length(M);
        if (!(len > 0) || !(lum_P > 0)) continue;
        out.push_back(directional(M / len, scale * P * std::min(1.0, len / lum_P)));
    }
    return out;
}

void append_environment_lights(const Light& light, std::vector<ClsDirectionalLight>& out) {
    if (!light.environment || light.scale == 0.0f) return;
    const EnvironmentMap& map = *light.environment;
    const double rotation = glm::radians(static_cast<double>(light.rotation_deg));
    if (light.method == "median-cut") {
        const auto lights = median_cut_lights(map, rotation, light.scale, light.median_cut_lights);
        out.insert(out.end(), lights.begin(), lights.end());
        return;
    }
    // "exact": one directional light a texel; a texel of zero radiance adds exactly 0, skipped.
    for (int j = 0; j < map.height; ++j) {
        const double dw = light.scale * texel_solid_angle(j, map.width, map.height);
        for (int i = 0; i < map.width; ++i) {
            const float* L = map.texel(i, j);
            if (L[0] == 0.0f && L[1] == 0.0f && L[2] == 0.0f) continue;
            out.push_back(directional(environment_texel_direction(i, j, map.width, map.height, rotation),
                                      glm::dvec3(L[0], L[1], L[2]) * dw));
        }
    }
}

namespace {

// Bilinear lookup of the map in direction d (docs/environment.md): texel centres at
// ((i+0.5)/W, (j+0.5)/H); longitude wraps, latitude clamps at the poles.
glm::dvec3 lookup(const EnvironmentMap& map, double rotation, const glm::dvec3& d) {
    const int W = map.width, H = map.height;
    const double theta = std::acos(std::clamp(d.y, -1.0, 1.0));
    double u = (std::atan2(d.x, -d.z) - rotation) / (2.0 * kPi) + 0.5;
    u -= std::floor(u);
    const double x = u * W - 0.5, y = theta / kPi * H - 0.5;
    const int xi = static_cast<int>(std::floor(x)), yi = static_cast<int>(std::floor(y));
    const double fx = x - xi, fy = y - yi;
    const int i0 = (xi % W + W) % W, i1 = (i0 + 1) % W;
    const int j0 = std::clamp(yi, 0, H - 1), j1 = std::clamp(yi + 1, 0, H - 1);
    glm::dvec3 out(0.0);
    for (int c = 0; c < 3; ++c) {
        const double top = map.texel(i0, j0)[c] * (1 - fx) + map.texel(i1, j0)[c] * fx;
        const double bottom = map.texel(i0, j1)[c] * (1 - fx) + map.texel(i1, j1)[c] * fx;
        out[c] = top * (1 - fy) + bottom * fy;
    }
    return out;
}

}  // namespace

void fill_environment_background(const Scene& scene, ShadedImage& img) {
    std::vector<const Light*> visible;
    for (const Light& l : scene.lights)
        if (l.type == LightType::Environment && l.visible && l.environment) visible.push_back(&l);
    if (visible.empty()) return;
    const CameraFrame cf = make_camera_frame(scene.camera);
    for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
            const size_t p = static_cast<size_t>(y) * img.width + x;
            if (img.covered[p]) continue;
            const glm::dvec3 d = cf.ray_direction(x + 0.5, y + 0.5);
            glm::dvec3 L(0.0);
            for (const Light* l : visible)
                L += double(l->scale) * lookup(*l->environment, glm::radians(double(l->rotation_deg)), d);
            for (int c = 0; c < 3; ++c) img.rgb[p * 3 + c] = static_cast<float>(L[c]);
        }
}

bool has_fast_environment(const Scene& scene) {
    for (const Light& l : scene.lights)
        if (l.type == LightType::Environment && l.method != "exact") return true;
    return false;
}

Scene with_exact_environment(const Scene& scene) {
    Scene s = scene;
    for (Light& l : s.lights)
        if (l.type == LightType::Environment) l.method = "exact";
    return s;
}

nlohmann::json fast_vs_exact_errors(const ShadedImage& fast, const ShadedImage& exact) {
    const size_t pixels = static_cast<size_t>(exact.width) * exact.height;
    double max_e = 0;
    for (size_t p = 0; p < pixels; ++p)
        if (exact.covered[p])
            for (int c = 0; c < 3; ++c) max_e = std::max(max_e, std::abs(double(exact.rgb[p * 3 + c])));
    const double floor = 1e-3 * max_e;
    struct Bucket {
        const char* name;
        std::vector<double> rel;
    };
    std::vector<Bucket> buckets = {{"all", {}}, {"Ns<10", {}}, {"10<=Ns<100", {}},
                                   {"Ns>=100", {}}, {"diffuse_dominated", {}}};
    for (size_t p = 0; p < pixels; ++p) {
        if (!exact.covered[p]) continue;
        double rel = 0;
        for (int c = 0; c < 3; ++c) {
            const double e = exact.rgb[p * 3 + c], f = fast.rgb[p * 3 + c];
            const double denom = std::max(std::abs(e), floor);
            rel = std::max(rel, denom > 0 ? std::abs(f - e) / denom : (f == e ? 0.0 : INFINITY));
        }
        const float Ns = exact.Ns[p];
        buckets[0].rel.push_back(rel);
        buckets[Ns < 10 ? 1 : Ns < 100 ? 2 : 3].rel.push_back(rel);
        const double ks = exact.Ks[p * 3] + exact.Ks[p * 3 + 1] + exact.Ks[p * 3 + 2];
        const double kd = exact.Kd[p * 3] + exact.Kd[p * 3 + 1] + exact.Kd[p * 3 + 2];
        if (ks <= 0.1 * kd) buckets[4].rel.push_back(rel);
    }
    nlohmann::json out = nlohmann::json::object();
    for (Bucket& b : buckets) {
        nlohmann::json j = {{"pixels", b.rel.size()}};
        if (!b.rel.empty()) {
            double sum = 0;
            for (double r : b.rel) sum += r;
            const size_t k = std::min(b.rel.size() - 1,
                                      static_cast<size_t>(std::ceil(0.99 * b.rel.size())) - 1);
            std::nth_element(b.rel.begin(), b.rel.begin() + k, b.rel.end());
            j["mean_rel_err"] = sum / b.rel.size();
            j["p99_rel_err"] = b.rel[k];
        }
        out[b.name] = j;
    }
    return out;
}

}  // namespace clshade
