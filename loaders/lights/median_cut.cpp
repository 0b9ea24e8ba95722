#include "loaders/lights/median_cut.h"

#include <algorithm>
#include <cmath>
#include <queue>

#include "common/math.h"
#include "loaders/environment.h"

namespace clshade {

// SPEC §3.3: Δω = (2π/W)(π/H)·sinθ with θ = π(j+0.5)/H.
double environment_texel_solid_angle(int j, int W, int H) {
    return (2.0 * kPi / W) * (kPi / H) * std::sin(kPi * (j + 0.5) / H);
}

namespace {

// Rec. 709 luminance: the energy median cut balances.
double luminance(const float* L) { return 0.2126 * L[0] + 0.7152 * L[1] + 0.0722 * L[2]; }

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
            const double dw = environment_texel_solid_angle(j, W_, H_);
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
        if (below(mid) >= 0.5 * r.energy)
            last = mid;
        else
            first = mid + 1;
    }
    const int c = first;
    a = r;
    b = r;
    if (along_x)
        a.x1 = b.x0 = c;
    else
        a.y1 = b.y0 = c;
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

std::vector<MedianCutLight> median_cut_lights(const EnvironmentMap& map, double rotation,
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
    std::vector<MedianCutLight> out;
    for (const Region& r : done) {
        glm::dvec3 P(0.0), M(0.0);
        for (int j = r.y0; j < r.y1; ++j) {
            const double dw = environment_texel_solid_angle(j, W, H);
            for (int i = r.x0; i < r.x1; ++i) {
                const float* L = map.texel(i, j);
                P += glm::dvec3(L[0], L[1], L[2]) * dw;
                M += luminance(L) * dw * environment_texel_direction(i, j, W, H, rotation);
            }
        }
        const double lum_P = 0.2126 * P.x + 0.7152 * P.y + 0.0722 * P.z;
        const double len = glm::length(M);
        if (!(len > 0) || !(lum_P > 0)) continue;
        out.push_back({M / len, scale * P * std::min(1.0, len / lum_P)});
    }
    return out;
}

}  // namespace clshade
