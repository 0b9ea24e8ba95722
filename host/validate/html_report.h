// clshade — DIR/index.html of `validate --report DIR`: one self-contained static page (inline CSS,
// a few lines of inline JS, nothing fetched from the network) beside the report's images.
//
// Sections, top to bottom:
//   verdict      PASS/FAIL banner with the scene, the device, the tolerance and the largest rel
//   images       kernel.png and reference.png side by side (relative links; the worst pixel ringed)
//   heatmap      error_heatmap.png and its legend (the same false-colour scale, decades, tolerance)
//   summary      the `validate --json` numbers (ReportInputs::summary, or the metrics when null)
//   worst pixels the 20 covered pixels of largest rel: position, triangle, material, both RGBs
//   histogram    per-pixel rel in log decades (<1e-7 … ≥1e-1, uncovered) as CSS bars with counts
//   approximations  each kind of summary["approximations"] as a generic table (nested → nested)
// Every string that comes from the scene or the summary is HTML-escaped; bytes that are not valid
// UTF-8 (and control characters) are shown as \xNN.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

#include "host/validate/report.h"

namespace clshade {

// Escapes `s` for HTML text or a quoted attribute value: & < > " ' become entities; valid UTF-8
// passes through; every byte of an invalid sequence, every C0 control and DEL becomes "\xNN"
// (upper-case hex), so the result is always valid UTF-8.
std::string html_escape(std::string_view s);

// The histogram's buckets: [0] rel < 1e-7, [1] 1e-7 ≤ rel < 1e-6, …, [6] 1e-2 ≤ rel < 1e-1,
// [7] rel ≥ 1e-1 (and NaN), [8] pixels the reference does not cover. `rel_map` is
// relative_error_map(kernel, reference); covered[p] is the reference's coverage.
constexpr std::size_t kRelHistogramBuckets = 9;
std::array<std::size_t, kRelHistogramBuckets> rel_histogram(
    const std::vector<double>& rel_map, const std::vector<unsigned char>& covered);

// The whole page. in.kernel, in.reference and in.metrics are required; in.scene and in.vis may be
// null (the worst-pixel table then shows "—"). rel_map as for rel_histogram.
std::string html_report(const ReportInputs& in, const std::vector<double>& rel_map);

// Writes html_report(in, rel_map) to DIR/index.html atomically.
void write_html_report(const std::string& dir, const ReportInputs& in,
                       const std::vector<double>& rel_map);

}  // namespace clshade
