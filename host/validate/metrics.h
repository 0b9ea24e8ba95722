// clshade — the SPEC §6 judge: kernel image vs reference image, pixel by pixel.
//
//   rel = |k − r| / max(|r|, 1e-3 · max_r) per covered pixel and channel, max_r the largest
//   reference value over covered pixels. A NaN kernel value is infinitely wrong; a pixel that only
//   one side covers is a failing pixel of its own.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "loaders/image.h"
#include "reference/reference.h"

namespace clshade {

struct ValidationMetrics {
    size_t pixels = 0;
    size_t covered = 0;
    double max_rel_err = 0;
    double mean_rel_err = 0;  // over covered pixels × channels
    double max_abs_err = 0;
    double rmse = 0;            // over covered pixels × channels
    double psnr_db = 0;         // 20·log10(max_r / rmse); +inf when identical
    size_t failing_pixels = 0;  // covered pixels with any channel's rel > rel_tol
    int worst_x = -1, worst_y = -1;
    double rel_tol = 1e-3;
    double max_r = 0;  // the largest reference value over covered pixels
    bool pass = true;
};

// rel = |k − r| / max(|r|, 1e-3 · max_r), per covered pixel and channel (SPEC §6).
ValidationMetrics compare_images(const ShadedImage& kernel, const reference::Image& ref,
                                 double rel_tol);

// Per-pixel largest rel over the channels (0 where uncovered), as compare_images defines it.
std::vector<double> relative_error_map(const ShadedImage& kernel, const reference::Image& ref);

nlohmann::json metrics_json(const ValidationMetrics& m);

}  // namespace clshade
