// clshade — `validate --report DIR`: what a person opens to see where and why the kernels and the
// reference differ.
//
// DIR/kernel.exr, DIR/reference.exr, DIR/kernel.png, DIR/reference.png, DIR/error_heatmap.png
// (log-scale false colour of rel, with a legend) and DIR/index.html (both images side by side,
// the heatmap, the worst pixels, an error histogram and every approximation's error).
#pragma once

#include <string>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "host/validate/metrics.h"
#include "loaders/image.h"
#include "loaders/scene.h"
#include "loaders/visibility.h"
#include "reference/reference.h"

namespace clshade {

struct ReportInputs {
    const ShadedImage* kernel = nullptr;          // required; with AOVs when the caller has them
    const reference::Image* reference = nullptr;  // required
    const ValidationMetrics* metrics = nullptr;   // required
    const Scene* scene = nullptr;                 // optional: material names of the worst pixels
    const VisibilityBuffer* vis = nullptr;        // optional: the triangle of each pixel
    nlohmann::json summary;                       // the `validate --json` object (may be null)
};

// The heatmap's scale: log10(rel) from kHeatmapLogLo (blue) to kHeatmapLogHi (red), with a
// legend strip of kHeatmapLegendRows rows below the image; heatmap_colour(t) is its false
// colour for t in [0, 1] (linear RGB). Shared by error_heatmap.png and index.html's legend.
constexpr double kHeatmapLogLo = -7.0, kHeatmapLogHi = -1.0;
constexpr int kHeatmapLegendRows = 40;
glm::vec3 heatmap_colour(double t);

// Writes the report into DIR (created if needed). Throws InputError naming DIR when it cannot.
void write_report(const std::string& dir, const ReportInputs& in);

}  // namespace clshade
