#include "host/validate/metrics.h"

#include <algorithm>
#include <cmath>

namespace clshade {

namespace {

double rel_floor(const reference::Image& ref) {
    double max_r = 0;
    for (size_t p = 0; p < ref.covered.size(); ++p)
        if (ref.covered[p])
            for (int c = 0; c < 3; ++c) max_r = std::max(max_r, std::abs(ref.rgb[p * 3 + c]));
    return max_r;
}

void check_same_size(const ShadedImage& k, const reference::Image& r) {
    if (k.width != r.width || k.height != r.height)
        throw std::logic_error("validate: kernel and reference images differ in size");
}

// |k − r|; a NaN on either side (or ∞ − ∞) is infinitely wrong, never skipped by a max or a sum.
double abs_error(double kv, double rv) {
    const double e = std::abs(kv - rv);
    return std::isnan(e) ? INFINITY : e;
}

// SPEC §6: |k − r| / max(|r|, floor), floor = 1e-3·max_r; infinite where it is not a number.
double rel_error(double abs_err, double rv, double floor) {
    const double denom = std::max(std::abs(rv), floor);
    const double rel = denom > 0 ? abs_err / denom : (abs_err == 0 ? 0.0 : INFINITY);
    return std::isnan(rel) ? INFINITY : rel;
}

}  // namespace

std::vector<double> relative_error_map(const ShadedImage& k, const reference::Image& r) {
    check_same_size(k, r);
    const double floor = 1e-3 * rel_floor(r);
    std::vector<double> map(static_cast<size_t>(k.width) * k.height, 0.0);
    for (size_t p = 0; p < map.size(); ++p) {
        if (!r.covered[p]) continue;
        for (int c = 0; c < 3; ++c) {
            const double rv = r.rgb[p * 3 + c];
            map[p] = std::max(map[p], rel_error(abs_error(k.rgb[p * 3 + c], rv), rv, floor));
        }
    }
    return map;
}

ValidationMetrics compare_images(const ShadedImage& k, const reference::Image& r, double rel_tol) {
    check_same_size(k, r);
    ValidationMetrics m;
    m.rel_tol = rel_tol;
    m.pixels = static_cast<size_t>(k.width) * k.height;
    m.max_r = rel_floor(r);
    const double floor = 1e-3 * m.max_r;
    double sum_rel = 0, sum_sq = 0;
    for (size_t p = 0; p < m.pixels; ++p) {
        // Kernel coverage must match too: a pixel only one side covers is a failure of its own
        // (one failing pixel, whatever its channels say).
        bool failing = bool(k.covered[p]) != bool(r.covered[p]);
        if (!r.covered[p]) {
            if (failing) ++m.failing_pixels;
            continue;
        }
        ++m.covered;
        for (int c = 0; c < 3; ++c) {
            const double rv = r.rgb[p * 3 + c];
            const double abs_err = abs_error(k.rgb[p * 3 + c], rv);
            const double rel = rel_error(abs_err, rv, floor);
            sum_rel += rel;
            sum_sq += abs_err * abs_err;
            m.max_abs_err = std::max(m.max_abs_err, abs_err);
            if (m.worst_x < 0 || rel > m.max_rel_err) {
                m.max_rel_err = rel;
                m.worst_x = static_cast<int>(p % k.width);
                m.worst_y = static_cast<int>(p / k.width);
            }
            if (!(rel <= rel_tol)) failing = true;
        }
        if (failing) ++m.failing_pixels;
    }
    const double n = 3.0 * static_cast<double>(m.covered);
    m.mean_rel_err = n > 0 ? sum_rel / n : 0;
    m.rmse = n > 0 ? std::sqrt(sum_sq / n) : 0;
    m.psnr_db = m.rmse > 0 ? 20.0 * std::log10(m.max_r / m.rmse) : INFINITY;
    m.pass = m.failing_pixels == 0 && m.max_rel_err <= rel_tol;
    return m;
}

nlohmann::json metrics_json(const ValidationMetrics& m) {
    auto finite_or_null = [](double v) -> nlohmann::json {
        return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
    };
    return {{"pixels", m.pixels},
            {"covered", m.covered},
            {"max_rel_err", finite_or_null(m.max_rel_err)},
            {"mean_rel_err", finite_or_null(m.mean_rel_err)},
            {"max_abs_err", finite_or_null(m.max_abs_err)},
            {"rmse", finite_or_null(m.rmse)},
            {"psnr_db", finite_or_null(m.psnr_db)},  // null: identical images (infinite PSNR)
            {"failing_pixels", m.failing_pixels},
            {"worst_pixel", {m.worst_x, m.worst_y}},
            {"rel_tol", m.rel_tol},
            {"max_reference_value", m.max_r},
            {"pass", m.pass}};
}

}  // namespace clshade
