// clshade — fits linearly transformed cosines (Heitz, Dupuy, Hill, Neubelt, SIGGRAPH 2016) to
// this project's own specular lobes (SPEC §3.2), and writes kernels/ltc_table.h, the table that
// the kernels and the reference both read for area lights' method "ltc" (SPEC §3.4).
//
//   build/ltc_fit kernels/ltc_table.h docs/data/ltc_fit_quality.csv
//
// Built by CMake, not run by the tests (it takes about eight minutes on two cores).
// docs/area_lights.md explains the fit; what follows is the exact procedure.
//
// The lobe. In the shading frame (N = +z, V = (sin θv, 0, cos θv)) the specular integrand of an
// area light is f(ω) = S(ω) for ω.z > 0 and 0 below (SPEC §3.4: ∫ L_e Ks S(ω) dω — S is not
// cosine-weighted), with S the Blinn-Phong max(0, N·H)^Ns or the Phong max(0, R·V)^Ns of §3.2.
// Its integral over the hemisphere is the cell's `norm`.
//
// The LTC. D(ω) = D_o(ω_o) |det M⁻¹| / ‖M⁻¹ω‖³, ω_o = M⁻¹ω/‖M⁻¹ω‖, with the base
// D_o = w · max(0, ω_o.z)/π + (1 − w) · [ω_o.z > 0]/(2π) (a clamped cosine and the uniform
// hemisphere: both have closed-form polygon integrals, and the uniform part fits the flat
// Blinn-Phong lobes of small Ns that a cosine cannot; w = 1 is Heitz's LTC), and
//   M⁻¹ = [[a, 0, b], [0, c, 0], [d, 0, 1]],   a, c > 0, a − b·d > 0,
// Heitz's four entries: d tilts the distribution's horizon away from N's (the lobes are cut by
// N's horizon while still large), so a polygon is clipped twice, to N's horizon and, through
// M⁻¹, to the distribution's. Only ω.z > 0 is ever integrated: f ≈ norm · scale · D there, with
// scale = 1 / ∫_{ω.z > 0} D (1 where d = 0).
//
// N's own cosine. A tilted distribution is 0 beyond its own horizon, where a wide lobe (small
// Ns) is still well above 0 (behind V, away from the mirror direction), so the fitted density is
// the mixture (1 − k) · scale · D + k · max(0, ω.z)/π: the second part is N's clamped cosine,
// untransformed, whose polygon integral is the diffuse term's (SPEC §3.4's Lambert closed form,
// which kernel and reference compute anyway). k = κ · 4 · N·V · (1 − N·V) with κ one value a row
// (kRowShares, for Ns ≤ kShareMaxNs; 0 for the narrower lobes), not a free value a cell: see
// fit_table.
//
// The fit. For each cell, minimise the L1 distance ∫_{ω.z > 0} |f/norm − scale·D| dω (twice the
// total-variation distance: every polygon's integral of f/norm and of scale·D differ by at most
// half of it; D there stands for the mixture) over (ln a, b/a, ln c, w, d) by Nelder-Mead for
// the row's k, warm-started from the neighbouring cell (the previous θv, its peak turned by the
// change of θv; the first column from the previous Ns), from its d and from d = 0, the better
// kept; a row's k is the share whose row has the least total L1. The integral combines, by the
// balance heuristic, a midpoint grid of 64 × 128 uniform in (1 − z_o, φ_o) of a reference LTC's
// original space mapped through its M (dω = |det M| / ‖M ω_o‖³ dω_o: the samples follow the lobe at
// any Ns) and one of N's hemisphere (it covers what a tilted distribution leaves out); the
// reference LTC is the previous round's fit (two rounds). `norm`, `scale` and the reported error
// use 256 × 512 grids of the final fit.
//
// The table. Rows: x = log2(1 + Ns) uniform in [0, log2(1 + 10000)] (kNs rows, Ns = 0 … 10000);
// columns: u = sqrt(1 − cos θv) uniform in [0, 1] (kNv columns). Entry:
// (a, b, c, norm · scale · (1 − k), w, d, norm · k / π, 0): the specular integral over a polygon
// is entry 3 × the LTC's integral + entry 6 × the diffuse integral ∫ max(0, N·ω) dω.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <string>
#include <thread>
#include <vector>

namespace {

constexpr int kNs = 32, kNv = 32;
constexpr double kNsMax = 10000.0;
constexpr double kPi = 3.14159265358979323846;

struct V3 {
    double x, y, z;
};
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
double len(V3 a) { return std::sqrt(dot(a, a)); }

// S(ω) for ω.z > 0 (the caller masks the lower hemisphere); 0^Ns is 0, Ns = 0 included.
double lobe(bool phong, double Ns, V3 w, V3 V) {
    double base;
    if (phong) {
        base = 2.0 * w.z * V.z - dot(w, V);  // R·V, R = 2(N·ω)N − ω
    } else {
        const V3 H = w + V;
        const double l = len(H);
        base = l > 0 ? H.z / l : 0.0;
    }
    return base > 0 ? std::pow(base, Ns) : 0.0;
}

struct Ltc {
    double a = 1, b = 0, c = 1;  // M⁻¹ = [[a,0,b],[0,c,0],[d,0,1]], det M⁻¹ = c (a − b d) > 0
    double d = 0;
    double w = 1;      // the clamped cosine's weight; 1 − w: the uniform hemisphere's
    double k = 0;      // the untransformed clamped cosine's share (N's own, max(0, ω.z)/π)
    double scale = 1;  // 1 / ∫ D over ω.z > 0 (set by normalise)
    double det() const { return c * (a - b * d); }
    // D(ω): ω_o = M⁻¹ω, l = ‖ω_o‖, and for ω_o.z > 0
    // D = w · ω_o.z·det / (π l⁴) + (1 − w) · det / (2π l³) (0 elsewhere), times `scale`.
    double eval(V3 v) const {
        const V3 o{a * v.x + b * v.z, c * v.y, d * v.x + v.z};
        if (!(o.z > 0)) return 0.0;
        const double l2 = dot(o, o), l = std::sqrt(l2), k = det();
        return scale * (w * o.z * k / (kPi * l2 * l2) + (1 - w) * k / (2 * kPi * l2 * l));
    }
    // ω = M ω_o / ‖M ω_o‖ and the Jacobian dω/dω_o = |det M| / ‖M ω_o‖³, det M = 1/det M⁻¹;
    // M = [[1/(a − bd), 0, −b/(a − bd)], [0, 1/c, 0], [−d/(a − bd), 0, a/(a − bd)]].
    V3 map(V3 o, double& jac) const {
        const double e = a - b * d;
        const V3 m{(o.x - b * o.z) / e, o.y / c, (a * o.z - d * o.x) / e};
        const double l = len(m);
        jac = 1.0 / (det() * l * l * l);
        return {m.x / l, m.y / l, m.z / l};
    }
    // The density the ω_o-uniform samples of this LTC have at ω (per unit solid angle, for
    // one sample of a set of one): (1/2π) · dω_o/dω where ω_o.z > 0, else 0.
    double sample_density(V3 v) const {
        const V3 o{a * v.x + b * v.z, c * v.y, d * v.x + v.z};
        if (!(o.z > 0)) return 0.0;
        const double l = len(o);
        return det() / (l * l * l) / (2 * kPi);
    }
};

constexpr int kParams = 5;  // ln a, b/a, ln c, w, d (k is the row's, held fixed)
using Params = std::array<double, kParams>;

struct Samples {
    std::vector<V3> w;
    std::vector<double> weight;  // dω of each sample
};

// Two midpoint grids of nz × nphi points, combined by the balance heuristic: the hemisphere in
// the original space of `ref` mapped through its M (they follow the lobe at any Ns), and N's
// upper hemisphere itself (they cover what ref's distribution leaves out once d tilts its
// horizon). Only samples above N's horizon are kept: the polygon is clipped there, so D below
// it never counts.
Samples make_samples(const Ltc& ref, int nz, int nphi) {
    Samples s;
    const double n = double(nz) * nphi;
    auto grid = [&](auto&& add) {
        for (int i = 0; i < nz; ++i) {
            const double z = 1.0 - (i + 0.5) / nz;
            const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
            for (int j = 0; j < nphi; ++j) {
                const double phi = 2.0 * kPi * (j + 0.5) / nphi;
                add(V3{r * std::cos(phi), r * std::sin(phi), z});
            }
        }
    };
    auto keep = [&](V3 w) {
        if (!(w.z > 0)) return;
        // 1 / (n·p_ref + n·p_uniform), p_uniform = 1/(2π) over N's hemisphere
        const double density = n * ref.sample_density(w) + n / (2 * kPi);
        s.w.push_back(w);
        s.weight.push_back(1.0 / density);
    };
    grid([&](V3 o) {
        double jac;
        keep(ref.map(o, jac));
    });
    grid(keep);
    return s;
}

// `scale` = 1 / ∫ D over ω.z > 0 (the part of the distribution that N's horizon keeps), by the
// same samples.
void normalise(Ltc& l, const Samples& s) {
    l.scale = 1.0;
    double up = 0;
    for (size_t k = 0; k < s.w.size(); ++k) up += l.eval(s.w[k]) * s.weight[k];
    l.scale = up > 0 ? 1.0 / up : 1.0;
}

struct Cell {
    Ltc ltc;
    double norm = 0, l1 = 0;
};

struct Target {
    std::vector<double> f;  // f at the samples
    double norm = 0;
};

Target target(const Samples& s, bool phong, double Ns, V3 V) {
    Target t;
    t.f.resize(s.w.size());
    for (size_t k = 0; k < s.w.size(); ++k) {
        t.f[k] = lobe(phong, Ns, s.w[k], V);
        t.norm += t.f[k] * s.weight[k];
    }
    return t;
}

// The fitted density at ω (ω.z > 0): (1 − k) · scale · D(ω) + k · ω.z/π.
double mixture(const Ltc& l, V3 v) { return (1 - l.k) * l.eval(v) + l.k * v.z / kPi; }

double l1_error(Ltc l, const Samples& s, const Target& t) {
    normalise(l, s);
    double e = 0;
    const double inv = t.norm > 0 ? 1.0 / t.norm : 0.0;
    for (size_t k = 0; k < s.w.size(); ++k)
        e += std::abs(t.f[k] * inv - mixture(l, s.w[k])) * s.weight[k];
    return e;
}

Ltc from_params(const Params& p) {
    Ltc l;
    l.a = std::exp(p[0]);
    l.b = p[1] * l.a;
    l.c = std::exp(p[2]);
    l.w = p[3];
    l.d = p[4];
    return l;
}
Params to_params(const Ltc& l) { return {std::log(l.a), l.b / l.a, std::log(l.c), l.w, l.d}; }

// Nelder-Mead (reflection 1, expansion 2, contraction ½, shrink ½).
Params nelder_mead(const std::function<double(const Params&)>& fn, Params start, double step,
                   int iterations) {
    constexpr int n = kParams;
    std::array<Params, n + 1> x;
    std::array<double, n + 1> fx;
    for (int i = 0; i <= n; ++i) {
        x[i] = start;
        if (i > 0) x[i][i - 1] += i >= 4 ? -step : step;  // w starts at its upper bound 1; d < 0
        fx[i] = fn(x[i]);
    }
    for (int it = 0; it < iterations; ++it) {
        std::array<int, n + 1> order;
        for (int i = 0; i <= n; ++i) order[i] = i;
        std::sort(order.begin(), order.end(), [&](int p, int q) { return fx[p] < fx[q]; });
        auto xs = x;
        auto fs = fx;
        for (int i = 0; i <= n; ++i) {
            x[i] = xs[order[i]];
            fx[i] = fs[order[i]];
        }
        Params centroid{};
        for (int i = 0; i < n; ++i)
            for (int d = 0; d < n; ++d) centroid[d] += x[i][d] / n;
        auto along = [&](double t) {
            Params r;
            for (int d = 0; d < n; ++d) r[d] = centroid[d] + t * (x[n][d] - centroid[d]);
            return r;
        };
        const auto xr = along(-1.0);
        const double fr = fn(xr);
        if (fr < fx[0]) {
            const auto xe = along(-2.0);
            const double fe = fn(xe);
            if (fe < fr) {
                x[n] = xe;
                fx[n] = fe;
            } else {
                x[n] = xr;
                fx[n] = fr;
            }
        } else if (fr < fx[n - 1]) {
            x[n] = xr;
            fx[n] = fr;
        } else {
            const auto xc = fr < fx[n] ? along(-0.5) : along(0.5);
            const double fc = fn(xc);
            if (fc < std::min(fr, fx[n])) {
                x[n] = xc;
                fx[n] = fc;
            } else {
                for (int i = 1; i <= n; ++i) {
                    for (int d = 0; d < n; ++d) x[i][d] = x[0][d] + 0.5 * (x[i][d] - x[0][d]);
                    fx[i] = fn(x[i]);
                }
            }
        }
    }
    int best = 0;
    for (int i = 1; i <= n; ++i)
        if (fx[i] < fx[best]) best = i;
    return x[best];
}

double row_ns(int i) { return std::exp2(double(i) / (kNs - 1) * std::log2(1.0 + kNsMax)) - 1.0; }
double col_cos(int j) {
    const double u = double(j) / (kNv - 1);
    return std::max(1.0 - u * u, 0.02);  // the last column: V 1.1° above the horizon
}

Cell evaluate_cell(bool phong, double Ns, double cos_v, const Ltc& ltc) {
    const V3 V{std::sqrt(std::max(0.0, 1.0 - cos_v * cos_v)), 0.0, cos_v};
    Cell c;
    c.ltc = ltc;
    const Samples s = make_samples(ltc, 256, 512);
    const Target t = target(s, phong, Ns, V);
    normalise(c.ltc, s);
    c.norm = t.norm;  // ∫ S over the hemisphere; the table holds norm · scale
    c.l1 = l1_error(ltc, s, t);
    return c;
}

// The cell's fit from `start`, with start.k (N's own cosine's share) held: k is the row's.
Cell fit_cell(bool phong, double Ns, double cos_v, const Ltc& start) {
    const V3 V{std::sqrt(std::max(0.0, 1.0 - cos_v * cos_v)), 0.0, cos_v};
    Ltc ref = start;
    for (int round = 0; round < 2; ++round) {
        const Samples s = make_samples(ref, 64, 128);
        const Target t = target(s, phong, Ns, V);
        // Bounded: a, c in [1e-3, 1e4], |b/a| ≤ 1e3 (outside, or where the error is not a
        // number, the objective is 1e9), and a round that does not improve keeps its start.
        auto fn = [&](const Params& p) {
            // d: |d| ≤ 10 and det M⁻¹ = c (a − b d) > 0 (a − b d ≥ a/100, so M stays tame)
            if (!(std::abs(p[0]) < 9.2 && std::abs(p[2]) < 9.2 && std::abs(p[1]) < 1e3 &&
                  p[3] >= 0 && p[3] <= 1 && std::abs(p[4]) <= 10 && 1.0 - p[1] * p[4] >= 0.01))
                return 1e9;
            Ltc l = from_params(p);
            l.k = start.k;
            const double e = l1_error(l, s, t);
            return std::isfinite(e) ? e : 1e9;
        };
        const Params best = nelder_mead(fn, to_params(ref), round == 0 ? 0.2 : 0.05, 120);
        if (fn(best) < fn(to_params(ref))) {
            ref = from_params(best);
            ref.k = start.k;
        }
    }
    return evaluate_cell(phong, Ns, cos_v, ref);
}

// N's cosine's share in the cell of view cosine N·V: κ · 4 · N·V · (1 − N·V), 0 at normal and
// at grazing view (where it does not help the fit), κ at N·V = ½.
double share(double kappa, double cos_v) { return kappa * 4.0 * cos_v * (1.0 - cos_v); }

// One row (one Ns) along θv with N's cosine at share(κ, N·V): column 0 from `first`, every next
// column warm-started from the previous one.
std::vector<Cell> fit_row(bool phong, int i, double kappa, Ltc first) {
    std::vector<Cell> row(kNv);
    first.k = share(kappa, col_cos(0));
    row[0] = fit_cell(phong, row_ns(i), col_cos(0), first);
    for (int j = 1; j < kNv; ++j) {
        // The previous column's fit, its peak (−b/a, 0, 1) turned by the change of θv: the lobe
        // follows V's mirror image, and a start whose samples miss a narrow lobe cannot find it.
        Ltc start_j = row[j - 1].ltc;
        const double turn = std::acos(col_cos(j)) - std::acos(col_cos(j - 1));
        const double peak = std::atan(start_j.b / start_j.a) + turn;
        start_j.b = start_j.a * std::tan(std::min(peak, 1.5));
        start_j.k = share(kappa, col_cos(j));
        row[j] = fit_cell(phong, row_ns(i), col_cos(j), start_j);
        // And from the same start with the horizon untilted (d = 0): where the lobe is a sliver
        // at a grazing horizon, the tilted start can lead the search astray; the better stays.
        if (start_j.d != 0.0) {
            Ltc flat = start_j;
            flat.d = 0.0;
            const Cell other = fit_cell(phong, row_ns(i), col_cos(j), flat);
            if (other.l1 < row[j].l1) row[j] = other;
        }
        // Lost (at grazing V and Ns in the thousands the lobe is a sliver at the horizon that
        // the samples can miss): the previous column's fit, evaluated here.
        if (!(row[j].l1 < 1.0)) {
            Ltc previous = row[j - 1].ltc;
            previous.k = start_j.k;
            row[j] = evaluate_cell(phong, row_ns(i), col_cos(j), previous);
        }
    }
    return row;
}

// N's cosine's share is share(κ, N·V), κ one value a row: a share that changes freely from cell
// to cell makes the bilinear lookup mix unlike fits, which shows as contours across a sphere,
// and a share already large at normal view moves the row's first fits into another minimum than
// its oblique ones (a jump between neighbouring columns: a ring). Rows of Ns ≤ 12 try these κ and
// keep the one whose row has the least total L1; narrower lobes take 0 (the share that fits them
// best).
constexpr double kRowShares[] = {0.0, 0.3, 0.6, 0.9};
constexpr double kShareMaxNs = 12.0;

std::vector<Cell> fit_table(bool phong) {
    std::vector<Cell> cells(kNs * kNv);
    // The first column at k = 0, row by row (each warm-starts the next), then every row along θv
    // on its own thread, for each of its shares.
    std::vector<Ltc> first(kNs);
    Ltc start;
    for (int i = 0; i < kNs; ++i) {
        first[i] = start;
        start = fit_cell(phong, row_ns(i), col_cos(0), start).ltc;
    }
    const unsigned threads = std::max(1u, std::thread::hardware_concurrency());
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < threads; ++t)
        pool.emplace_back([&, t] {
            for (int i = int(t); i < kNs; i += int(threads)) {
                std::vector<Cell> best;
                double best_sum = 0;
                for (const double kappa : kRowShares) {
                    if (kappa > 0 && row_ns(i) > kShareMaxNs) break;
                    std::vector<Cell> row = fit_row(phong, i, kappa, first[i]);
                    double sum = 0;
                    for (const Cell& c : row) sum += c.l1;
                    if (best.empty() || sum < best_sum) {
                        best = std::move(row);
                        best_sum = sum;
                    }
                }
                std::copy(best.begin(), best.end(), cells.begin() + i * kNv);
            }
        });
    for (auto& th : pool) th.join();
    return cells;
}

void write_table(FILE* f, const char* name, const std::vector<Cell>& cells) {
    std::fprintf(f, "CLS_LTC_CONST float %s[CLS_LTC_NS * CLS_LTC_NV * 8] = {\n", name);
    for (int i = 0; i < kNs; ++i) {
        std::fprintf(f, "    /* Ns = %.6g */\n", row_ns(i));
        for (int j = 0; j < kNv; ++j) {
            const Cell& c = cells[i * kNv + j];
            std::fprintf(f, "    %#.9gf, %#.9gf, %#.9gf, %#.9gf, %#.9gf, %#.9gf, %#.9gf, 0.0f,\n",
                         c.ltc.a, c.ltc.b, c.ltc.c, c.norm * c.ltc.scale * (1 - c.ltc.k), c.ltc.w,
                         c.ltc.d, c.norm * c.ltc.k / kPi);
        }
    }
    std::fprintf(f, "};\n\n");
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 3) {
        std::fprintf(stderr, "usage: ltc_fit OUT_TABLE.h OUT_QUALITY.csv\n");
        return 2;
    }
    const std::vector<Cell> blinn = fit_table(false), phong = fit_table(true);
    FILE* f = std::fopen(argv[1], "w");
    if (!f) return 3;
    std::fprintf(f,
                 "/* clshade — linearly transformed cosines fitted to SPEC §3.2's specular lobes, "
                 "for area\n"
                 " * lights' method \"ltc\" (SPEC §3.4). GENERATED by tools/ltc_fit.cpp "
                 "(build/ltc_fit); do not edit.\n"
                 " * Data shared by the kernels (kernels/lights/area.h) and the reference "
                 "(reference/lights/area.cpp).\n"
                 " *\n"
                 " * Row i: x = log2(1 + Ns) = i / (CLS_LTC_NS - 1) * log2(1 + CLS_LTC_NS_MAX); "
                 "column j:\n"
                 " * u = sqrt(1 - N.V) = j / (CLS_LTC_NV - 1). Entry (a, b, c, norm, w, d, k, 0):\n"
                 " * M^-1 = [[a,0,b],[0,c,0],[d,0,1]] in the frame (x toward V's tangent part, "
                 "y = N x x,\n"
                 " * z = N); the distribution w * (clamped cosine) + (1 - w) * (uniform "
                 "hemisphere) through M;\n"
                 " * norm = (1 - share) * the lobe's hemisphere integral of S over the "
                 "distribution's integral\n"
                 " * above N's horizon; k = share * that integral / pi, the weight of N's own "
                 "clamped cosine:\n"
                 " * the specular integral = norm * (the distribution's) + k * (the diffuse "
                 "integral).\n"
                 " * Looked up bilinearly in (x, u), clamped at the edges (docs/area_lights.md). "
                 "*/\n"
                 "#ifndef CLS_LTC_TABLE_H\n#define CLS_LTC_TABLE_H\n\n/* clang-format off */\n"
                 "#ifdef __OPENCL_C_VERSION__\n#define CLS_LTC_CONST __constant\n#else\n"
                 "#define CLS_LTC_CONST static const\n#endif\n\n"
                 "#define CLS_LTC_NS %d\n#define CLS_LTC_NV %d\n#define CLS_LTC_NS_MAX %.1ff\n\n",
                 kNs, kNv, kNsMax);
    write_table(f, "cls_ltc_blinn_phong", blinn);
    write_table(f, "cls_ltc_phong", phong);
    std::fprintf(f, "/* clang-format on */\n\n#endif /* CLS_LTC_TABLE_H */\n");
    std::fclose(f);
    FILE* q = std::fopen(argv[2], "w");
    if (!q) return 3;
    std::fprintf(q, "model,row,col,Ns,cos_theta_v,a,b,c,w,d,k,norm,scale,l1\n");
    for (int m = 0; m < 2; ++m)
        for (int i = 0; i < kNs; ++i)
            for (int j = 0; j < kNv; ++j) {
                const Cell& c = (m ? phong : blinn)[i * kNv + j];
                std::fprintf(q, "%s,%d,%d,%.6g,%.6g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.6g\n",
                             m ? "phong" : "blinn-phong", i, j, row_ns(i), col_cos(j), c.ltc.a,
                             c.ltc.b, c.ltc.c, c.ltc.w, c.ltc.d, c.ltc.k, c.norm, c.ltc.scale,
                             c.l1);
            }
    std::fclose(q);
    return 0;
}
