// clshade — the second half of every approximation's check (SPEC §6): the approximation against
// the exact model, reported under `approximations` in `validate --json`.
//
// The first half is the ordinary pass/fail: the kernel against the reference evaluating the same
// approximation (both read the same data, e.g. the median-cut light list). Here the reference's
// approximate image is compared with the reference's exact one: the approximation's own error,
// free of the kernel's float rounding.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "loaders/image.h"
#include "loaders/scene.h"
#include "reference/reference.h"

namespace clshade {

// The kinds of approximation a scene uses, as SPEC §6 names them ("environment", "area",
// "shadows"), each with its method ("median-cut"; "ltc", "sampled" or "ltc+sampled";
// "shadow-map"). Empty: the scene is shaded exactly.
struct ApproximationUse {
    std::string kind, method;
};
std::vector<ApproximationUse> approximations_in(const Scene& scene);

// The same scene with every approximation replaced by the exact model (environment lights'
// method "exact"; area lights' "exact", which only the reference evaluates).
Scene exact_scene(const Scene& scene);

// Per covered pixel rel = max over channels of |a − e| / max(|e|, 1e-3·max_e) (the SPEC §6 rel
// with the exact image as reference), its mean and 99th percentile (nearest rank) over all
// covered pixels, per Ns range ([0, 10), [10, 100), [100, ∞)) and over diffuse-dominated pixels
// (ΣKs ≤ 0.1·ΣKd): {"pixels", "mean_rel_err", "p99_rel_err", "by_material": {...}}.
// `materials` carries the Ns, Kd and Ks AOVs of the frame (the kernel's image).
nlohmann::json approximation_errors(const reference::Image& approx, const reference::Image& exact,
                                    const ShadedImage& materials);
// The same for two kernel images (benchmarks: the fast kernel path against the exact one).
nlohmann::json approximation_errors(const ShadedImage& approx, const ShadedImage& exact,
                                    const ShadedImage& materials);

}  // namespace clshade
