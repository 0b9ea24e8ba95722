#include "host/validate/report.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "common/errors.h"
#include "host/validate/html_report.h"
#include "loaders/image_io.h"

namespace clshade {

// --- the heatmap ----------------------------------------------------------------------------

namespace {

// A 3x5 bitmap font for the legend's labels: digits, 'e', '-', '.', '<', '>', '=' and a few
// letters. Each glyph is 5 rows of 3 bits, top row first.
const char* glyph(char c) {
    switch (c) {
        case '0':
            return "111101101101111";
        case '1':
            return "010110010010111";
        case '2':
            return "111001111100111";
        case '3':
            return "111001111001111";
        case '4':
            return "101101111001001";
        case '5':
            return "111100111001111";
        case '6':
            return "111100111101111";
        case '7':
            return "111001001010010";
        case '8':
            return "111101111101111";
        case '9':
            return "111101111001111";
        case 'e':
            return "000111111100111";
        case '-':
            return "000000111000000";
        case '.':
            return "000000000000010";
        case '<':
            return "001010100010001";
        case '>':
            return "100010001010100";
        case '=':
            return "000111000111000";
        case 'r':
            return "000110101100100";
        case 'l':
            return "110010010010111";
        case 't':
            return "010111010010011";
        case 'o':
            return "000111101101111";
        case ' ':
            return "000000000000000";
        default:
            return "111111111111111";
    }
}

void draw_text(std::vector<float>& rgb, int w, int h, int x0, int y0, const std::string& s,
               int scale) {
    for (size_t i = 0; i < s.size(); ++i) {
        const char* g = glyph(s[i]);
        for (int gy = 0; gy < 5; ++gy)
            for (int gx = 0; gx < 3; ++gx) {
                if (g[gy * 3 + gx] != '1') continue;
                for (int sy = 0; sy < scale; ++sy)
                    for (int sx = 0; sx < scale; ++sx) {
                        int x = x0 + (static_cast<int>(i) * 4 + gx) * scale + sx;
                        int y = y0 + gy * scale + sy;
                        if (x < 0 || y < 0 || x >= w || y >= h) continue;
                        for (int c = 0; c < 3; ++c) rgb[(size_t(y) * w + x) * 3 + c] = 1.0f;
                    }
            }
    }
}

}  // namespace

// Turbo-like false colour for t in [0, 1] (blue → green → yellow → red), linear RGB.
glm::vec3 heatmap_colour(double t) {
    t = std::clamp(t, 0.0, 1.0);
    const glm::vec3 stops[] = {{0.05f, 0.03f, 0.35f},
                               {0.0f, 0.45f, 0.9f},
                               {0.1f, 0.8f, 0.3f},
                               {0.95f, 0.85f, 0.1f},
                               {0.9f, 0.1f, 0.05f}};
    double x = t * 4.0;
    int i = std::min(3, static_cast<int>(x));
    float f = static_cast<float>(x - i);
    return glm::mix(stops[i], stops[i + 1], f);
}

void write_report(const std::string& dir, const ReportInputs& in) {
    const ShadedImage& kernel = *in.kernel;
    const reference::Image& ref = *in.reference;
    const ValidationMetrics& m = *in.metrics;
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (!fs::is_directory(dir)) throw InputError(dir, "", "cannot create the report folder");
    const int w = kernel.width, h = kernel.height;
    const size_t pixels = static_cast<size_t>(w) * h;

    write_image((fs::path(dir) / "kernel.exr").string(), kernel, {});
    write_image((fs::path(dir) / "kernel.png").string(), kernel, {});
    ShadedImage r;
    r.width = w;
    r.height = h;
    r.covered = ref.covered;
    r.rgb.resize(pixels * 3);
    for (size_t i = 0; i < pixels * 3; ++i) r.rgb[i] = static_cast<float>(ref.rgb[i]);
    write_image((fs::path(dir) / "reference.exr").string(), r, {});
    write_image((fs::path(dir) / "reference.png").string(), r, {});

    // Heatmap: log10(rel) from 1e-7 (blue) to 1e-1 (red); uncovered pixels dark grey; a legend
    // bar below the image with the decades marked and the tolerance drawn as a white tick.
    const double lo = kHeatmapLogLo, hi = kHeatmapLogHi;
    std::vector<double> rel = relative_error_map(kernel, ref);
    const int legend_h = kHeatmapLegendRows;
    const int H = h + legend_h;
    std::vector<float> img(static_cast<size_t>(w) * H * 3, 0.0f);
    for (size_t p = 0; p < pixels; ++p) {
        glm::vec3 c(0.08f);
        if (ref.covered[p]) {
            double l = rel[p] > 0 ? std::log10(rel[p]) : lo;
            c = heatmap_colour((l - lo) / (hi - lo));
        }
        for (int k = 0; k < 3; ++k) img[p * 3 + k] = c[k];
    }
    const int bar_y0 = h + 4, bar_y1 = h + 18;
    const int margin = std::min(10, w / 10);
    const int bar_w = std::max(1, w - 2 * margin);
    for (int x = 0; x < bar_w; ++x) {
        glm::vec3 c = heatmap_colour(static_cast<double>(x) / std::max(1, bar_w - 1));
        for (int y = bar_y0; y < bar_y1; ++y)
            for (int k = 0; k < 3; ++k) img[(size_t(y) * w + margin + x) * 3 + k] = c[k];
    }
    auto x_of = [&](double log_rel) {
        return margin + static_cast<int>((log_rel - lo) / (hi - lo) * (bar_w - 1));
    };
    const int scale = w >= 400 ? 2 : 1;
    for (int d = static_cast<int>(lo); d <= static_cast<int>(hi); ++d) {
        int x = x_of(d);
        for (int y = bar_y1; y < bar_y1 + 3 && y < H; ++y)
            for (int k = 0; k < 3; ++k) img[(size_t(y) * w + x) * 3 + k] = 1.0f;
        std::string label = "1e" + std::to_string(d);
        const int label_w = static_cast<int>(label.size()) * 4 * scale;
        const int lx = std::clamp(x - label_w / 2, 0, std::max(0, w - label_w));
        if (w >= 200 || d % 2 != 0) draw_text(img, w, H, lx, bar_y1 + 5, label, scale);
    }
    if (m.rel_tol > 0) {  // the tolerance: a white tick through the bar
        int x = x_of(std::clamp(std::log10(m.rel_tol), lo, hi));
        for (int y = bar_y0 - 3; y < bar_y1; ++y)
            if (x >= 0 && x < w)
                for (int k = 0; k < 3; ++k) img[(size_t(y) * w + x) * 3 + k] = 1.0f;
    }
    write_rgb((fs::path(dir) / "error_heatmap.png").string(), w, H, img);
    write_html_report(dir, in, rel);
}

}  // namespace clshade
