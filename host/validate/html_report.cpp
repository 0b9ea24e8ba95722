#include "host/validate/html_report.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <set>

#include <glm/glm.hpp>

#include "common/files.h"
#include "loaders/image_io.h"

namespace clshade {

using nlohmann::json;

// --- escaping -------------------------------------------------------------------------------

namespace {

void append_byte_escape(std::string& out, unsigned char b) {
    static const char* hex = "0123456789ABCDEF";
    out += "\\x";
    out += hex[b >> 4];
    out += hex[b & 15];
}

// Length of the valid UTF-8 sequence starting at s[i] (2..4), or 0 when it is not one.
size_t utf8_sequence(std::string_view s, size_t i) {
    auto at = [&](size_t k) -> unsigned { return static_cast<unsigned char>(s[k]); };
    auto cont = [&](size_t k, unsigned lo = 0x80, unsigned hi = 0xBF) {
        return k < s.size() && at(k) >= lo && at(k) <= hi;
    };
    const unsigned b = at(i);
    if (b >= 0xC2 && b <= 0xDF) return cont(i + 1) ? 2 : 0;
    if (b == 0xE0) return cont(i + 1, 0xA0) && cont(i + 2) ? 3 : 0;
    if ((b >= 0xE1 && b <= 0xEC) || b == 0xEE || b == 0xEF)
        return cont(i + 1) && cont(i + 2) ? 3 : 0;
    if (b == 0xED) return cont(i + 1, 0x80, 0x9F) && cont(i + 2) ? 3 : 0;  // no surrogates
    if (b == 0xF0) return cont(i + 1, 0x90) && cont(i + 2) && cont(i + 3) ? 4 : 0;
    if (b >= 0xF1 && b <= 0xF3) return cont(i + 1) && cont(i + 2) && cont(i + 3) ? 4 : 0;
    if (b == 0xF4) return cont(i + 1, 0x80, 0x8F) && cont(i + 2) && cont(i + 3) ? 4 : 0;
    return 0;
}

}  // namespace

std::string html_escape(std::string_view s) {
    std::string out;
    out.reserve(s.size() + 16);
    for (size_t i = 0; i < s.size();) {
        const unsigned char b = static_cast<unsigned char>(s[i]);
        if (b < 0x80) {
            switch (b) {
                case '&':
                    out += "&amp;";
                    break;
                case '<':
                    out += "&lt;";
                    break;
                case '>':
                    out += "&gt;";
                    break;
                case '"':
                    out += "&quot;";
                    break;
                case '\'':
                    out += "&#39;";
                    break;
                default:
                    if (b < 0x20 || b == 0x7F)
                        append_byte_escape(out, b);
                    else
                        out += static_cast<char>(b);
            }
            ++i;
            continue;
        }
        const size_t n = utf8_sequence(s, i);
        if (n == 0) {
            append_byte_escape(out, b);
            ++i;
        } else if (n == 2 && b == 0xC2 && static_cast<unsigned char>(s[i + 1]) < 0xA0) {
            // U+0080..U+009F: C1 controls, shown as their bytes like the C0 ones.
            append_byte_escape(out, b);
            append_byte_escape(out, static_cast<unsigned char>(s[i + 1]));
            i += 2;
        } else {
            out.append(s.substr(i, n));
            i += n;
        }
    }
    return out;
}

// --- the histogram --------------------------------------------------------------------------

namespace {

// Lower bounds of buckets 1..7; bucket k holds rel with kDecades[k-1] <= rel < kDecades[k].
constexpr double kDecades[7] = {1e-7, 1e-6, 1e-5, 1e-4, 1e-3, 1e-2, 1e-1};

size_t bucket_of(double rel) {
    if (std::isnan(rel)) return 7;
    size_t k = 0;
    while (k < 7 && rel >= kDecades[k]) ++k;
    return k;
}

}  // namespace

std::array<size_t, kRelHistogramBuckets> rel_histogram(const std::vector<double>& rel_map,
                                                       const std::vector<unsigned char>& covered) {
    std::array<size_t, kRelHistogramBuckets> counts{};
    for (size_t p = 0; p < covered.size(); ++p) {
        if (!covered[p])
            ++counts[8];
        else
            ++counts[bucket_of(p < rel_map.size() ? rel_map[p] : 0.0)];
    }
    return counts;
}

// --- formatting -----------------------------------------------------------------------------

namespace {

// The heatmap's scale and colours: host/validate/report.h.
constexpr double kLo = kHeatmapLogLo, kHi = kHeatmapLogHi;
constexpr int kLegendH = kHeatmapLegendRows;

std::string css_colour(const glm::vec3& linear) {
    char buf[32];
    auto c = [&](int k) {
        float v = linear[k];
        if (!std::isfinite(v)) v = 0;
        return static_cast<int>(std::lround(srgb_encode(v) * 255.0f));
    };
    std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c(0), c(1), c(2));
    return buf;
}

std::string fmt(const char* format, double v) {
    if (std::isnan(v)) return "NaN";
    if (std::isinf(v)) return v > 0 ? "∞" : "−∞";
    char buf[64];
    std::snprintf(buf, sizeof buf, format, v);
    return buf;
}
std::string sci(double v) { return fmt("%.3e", v); }
std::string num(double v) { return fmt("%.6g", v); }

std::string percent(size_t n, size_t total) {
    return total ? fmt("%.2f", 100.0 * static_cast<double>(n) / static_cast<double>(total)) + "%"
                 : "—";
}

bool rel_key(const std::string& key) { return key.find("rel") != std::string::npos; }

// A JSON value as HTML: scalars formatted (rel values in scientific notation), objects as
// key/value tables, arrays of scalars inline, arrays of objects as tables with a column per key.
std::string render_json(const json& v, const std::string& key = "") {
    switch (v.type()) {
        case json::value_t::null:
            return key == "psnr_db" ? "∞ (identical)" : "<span class=dim>null</span>";
        case json::value_t::boolean:
            if (key == "pass")
                return v.get<bool>() ? "<b class=ok>PASS</b>" : "<b class=bad>FAIL</b>";
            return v.get<bool>() ? "true" : "false";
        case json::value_t::number_integer:
            return std::to_string(v.get<std::int64_t>());
        case json::value_t::number_unsigned:
            return std::to_string(v.get<std::uint64_t>());
        case json::value_t::number_float: {
            const double d = v.get<double>();
            return rel_key(key) ? sci(d) : num(d);
        }
        case json::value_t::string:
            return html_escape(v.get_ref<const std::string&>());
        case json::value_t::array: {
            const bool scalars =
                std::all_of(v.begin(), v.end(), [](const json& e) { return !e.is_structured(); });
            if (scalars) {
                std::string s = "[";
                for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + render_json(v[i], key);
                return s + "]";
            }
            const bool objects =
                std::all_of(v.begin(), v.end(), [](const json& e) { return e.is_object(); });
            if (objects) {
                std::vector<std::string> cols;
                std::set<std::string> seen;
                for (const json& e : v)
                    for (const auto& [k, x] : e.items())
                        if (seen.insert(k).second) cols.push_back(k);
                std::string s = "<table class=grid><tr>";
                for (const auto& c : cols) s += "<th>" + html_escape(c) + "</th>";
                s += "</tr>";
                for (const json& e : v) {
                    s += "<tr>";
                    for (const auto& c : cols)
                        s += "<td>" + (e.contains(c) ? render_json(e[c], c) : std::string("—")) +
                             "</td>";
                    s += "</tr>";
                }
                return s + "</table>";
            }
            std::string s = "<ol class=plain>";
            for (const json& e : v) s += "<li>" + render_json(e, key) + "</li>";
            return s + "</ol>";
        }
        case json::value_t::object: {
            if (v.empty()) return "<span class=dim>{}</span>";
            std::string s = "<table class=kv>";
            for (const auto& [k, x] : v.items())
                s += "<tr><th>" + html_escape(k) + "</th><td>" + render_json(x, k) + "</td></tr>";
            return s + "</table>";
        }
        default:
            return "<span class=dim>?</span>";
    }
}

const char* kStyle = R"(
:root{--fg:#1d2330;--dim:#6b7385;--line:#dde1e8;--bg:#f6f7f9;--card:#fff;--ok:#13795b;--bad:#c0262d}
*{box-sizing:border-box}
body{margin:0;padding:24px 32px 48px;font:14px/1.45 system-ui,-apple-system,"Segoe UI",Roboto,sans-serif;color:var(--fg);background:var(--bg)}
h1{font-size:22px;margin:0 0 4px} h2{font-size:17px;margin:0 0 10px} h3{font-size:14px;margin:14px 0 6px}
section{background:var(--card);border:1px solid var(--line);border-radius:8px;padding:16px 18px;margin:0 0 18px}
.verdict{display:flex;gap:18px;align-items:center;border-left:8px solid var(--ok)}
.verdict.fail{border-left-color:var(--bad)}
.badge{font-size:24px;font-weight:700;padding:6px 16px;border-radius:6px;color:#fff;background:var(--ok)}
.fail .badge{background:var(--bad)}
.dim{color:var(--dim)} .ok{color:var(--ok)} .bad{color:var(--bad)}
.pair{display:grid;grid-template-columns:1fr 1fr;gap:16px}
figure{margin:0} figcaption{color:var(--dim);margin-top:4px}
.pic{position:relative;display:block;line-height:0;background:#000}
.pic img{width:100%;height:auto;image-rendering:pixelated;display:block}
.pic img.broken{min-height:60px;outline:3px dashed var(--bad)}
.ring{position:absolute;width:18px;height:18px;margin:-9px 0 0 -9px;border:2px solid #fff;border-radius:50%;box-shadow:0 0 0 2px #000;pointer-events:none}
.heat{display:grid;grid-template-columns:minmax(0,1fr) minmax(260px,1fr);gap:18px;align-items:start}
.scale{position:relative;height:18px;border-radius:3px;margin:6px 16px 24px}
.tick{position:absolute;top:18px;font-size:11px;white-space:nowrap;transform:translateX(-50%);color:var(--dim)}
.tick::before{content:"";position:absolute;left:50%;top:-4px;height:4px;border-left:1px solid var(--dim)}
.tol{position:absolute;top:-5px;bottom:0;margin-left:-1px;border-left:2px solid #fff;box-shadow:0 0 0 1px #000}
ul.legend{margin:6px 0 0;padding-left:18px} ul.legend li{margin:2px 0} ul.legend b{white-space:nowrap}
.cols{display:grid;grid-template-columns:minmax(0,1fr) minmax(0,1fr);gap:18px}
.cols>section{margin:0}
table{border-collapse:collapse;font-variant-numeric:tabular-nums}
table.kv th{text-align:left;font-weight:500;color:var(--dim);padding:2px 14px 2px 0;vertical-align:top;white-space:nowrap}
table.kv td{padding:2px 0;vertical-align:top}
table.kv table.kv{margin:0}
table.grid th,table.grid td{border-bottom:1px solid var(--line);padding:3px 10px 3px 0;text-align:right;vertical-align:middle;white-space:nowrap}
table.grid th{color:var(--dim);font-weight:500}
table.grid td.l,table.grid th.l{text-align:left;white-space:normal}
tr.over td.rel{color:var(--bad);font-weight:600}
.sw{display:inline-block;width:11px;height:11px;border:1px solid #999;vertical-align:-1px;margin-right:5px}
.hist{display:grid;grid-template-columns:max-content 1fr max-content max-content;gap:3px 10px;align-items:center}
.hist .bar{height:16px;border-radius:2px;min-width:1px}
.hist .lab{font-variant-numeric:tabular-nums;white-space:nowrap}
.hist .n{text-align:right;font-variant-numeric:tabular-nums}
.tag{font-size:11px;padding:0 5px;border-radius:3px;background:#fde8e8;color:var(--bad);margin-left:6px}
ol.plain{margin:0;padding-left:18px}
#images-loaded.warn{position:fixed;top:0;left:0;right:0;padding:8px 16px;background:var(--bad);color:#fff;font-weight:600}
code{font-size:12px}
@media (max-width:900px){.pair,.heat,.cols{grid-template-columns:1fr}}
)";

// Every <img> reports on window load whether it decoded: a marker for tests and a warning banner
// when a PNG is missing beside index.html.
const char* kScript = R"(
window.addEventListener('load', function () {
  var imgs = document.images, ok = 0, bad = 0;
  for (var i = 0; i < imgs.length; ++i) {
    if (imgs[i].complete && imgs[i].naturalWidth > 0) ++ok;
    else { ++bad; imgs[i].className += ' broken'; }
  }
  var d = document.createElement('div');
  d.id = 'images-loaded';
  d.setAttribute('data-loaded', ok);
  d.setAttribute('data-failed', bad);
  d.setAttribute('data-total', imgs.length);
  if (bad) {
    d.className = 'warn';
    d.textContent = bad + ' of ' + imgs.length +
        ' images did not load: keep the PNGs beside index.html.';
  }
  document.body.appendChild(d);
});
)";

struct Page {
    const ReportInputs& in;
    const std::vector<double>& rel;
    const ShadedImage& k;
    const reference::Image& r;
    const ValidationMetrics& m;
    json s;  // the summary shown: in.summary, or the metrics when it is null
    int w, h;
    size_t pixels;
    std::string out;

    Page(const ReportInputs& inputs, const std::vector<double>& rel_map)
        : in(inputs), rel(rel_map), k(*inputs.kernel), r(*inputs.reference), m(*inputs.metrics) {
        w = k.width;
        h = k.height;
        pixels = static_cast<size_t>(std::max(0, w)) * static_cast<size_t>(std::max(0, h));
        if (in.summary.is_object()) {
            s = in.summary;
        } else {
            s = metrics_json(m);
            if (in.scene) s["scene"] = in.scene->path;
            if (k.shade_ms > 0) s["kernel_ms"] = k.shade_ms;
        }
    }

    bool covered(size_t p) const { return p < r.covered.size() && r.covered[p]; }
    double rel_at(size_t p) const { return p < rel.size() ? rel[p] : 0.0; }
    bool pass() const {
        return s.contains("pass") && s["pass"].is_boolean() ? s["pass"].get<bool>() : m.pass;
    }
    double tol() const {
        return s.contains("rel_tol") && s["rel_tol"].is_number() ? s["rel_tol"].get<double>()
                                                                 : m.rel_tol;
    }
    std::string str(const char* key) const {
        return s.contains(key) && s[key].is_string() ? s[key].get<std::string>() : std::string();
    }

    // The triangle index of pixel p: the visibility buffer's, else the kernel's primid AOV.
    bool triangle_of(size_t p, std::uint32_t& prim) const {
        if (in.vis && in.vis->width == w && in.vis->height == h && p < in.vis->prim.size()) {
            prim = in.vis->prim[p];
            return true;
        }
        if (p < k.primid.size() && k.primid.size() == pixels) {
            prim =
                k.primid[p] < 0 ? VisibilityBuffer::kMiss : static_cast<std::uint32_t>(k.primid[p]);
            return true;
        }
        return false;
    }

    std::string material_of(std::uint32_t prim) const {
        if (!in.scene || prim == VisibilityBuffer::kMiss || prim >= in.scene->triangles.size())
            return "—";
        const std::uint32_t mi = in.scene->triangles[prim].material;
        if (mi >= in.scene->materials.size())
            return "<span class=dim>— (material " + std::to_string(mi) + " out of range)</span>";
        return html_escape(in.scene->materials[mi].name) + " <span class=dim>#" +
               std::to_string(mi) + "</span>";
    }

    void head() {
        std::string scene = str("scene");
        out +=
            "<!DOCTYPE html>\n<html lang=en>\n<head>\n<meta charset=\"utf-8\">\n"
            "<meta name=viewport content=\"width=device-width,initial-scale=1\">\n"
            "<title>clshade validate — " +
            html_escape(scene.empty() ? "report" : scene) + "</title>\n<style>" + kStyle +
            "</style>\n</head>\n<body>\n";
    }

    void verdict() {
        const bool ok = pass();
        out += "<section class=\"verdict" + std::string(ok ? "" : " fail") +
               "\" id=verdict><div class=badge>" + (ok ? "PASS" : "FAIL") + "</div><div>";
        out += "<h1>clshade validate: " +
               html_escape(str("scene").empty() ? "(scene)" : str("scene")) +
               "</h1><div class=dim>";
        if (!str("device").empty()) out += "device " + html_escape(str("device")) + " · ";
        out += std::to_string(w) + "×" + std::to_string(h) + " · max rel " + sci(m.max_rel_err) +
               " (tolerance " + sci(tol()) + ")";
        if (m.worst_x >= 0)
            out += " at [" + std::to_string(m.worst_x) + ", " + std::to_string(m.worst_y) + "]";
        out += " · " + std::to_string(m.failing_pixels) + " failing pixels</div>";
        out +=
            "<div class=dim>rel = |k − r| / max(|r|, 1e-3 · max_r) per covered pixel and channel "
            "(SPEC §6); k the kernel's value, r the reference's, max_r = " +
            num(m.max_r) + ".</div></div></section>\n";
    }

    std::string ring(int image_h) const {
        if (m.worst_x < 0 || m.worst_y < 0 || w <= 0 || image_h <= 0) return "";
        return "<span class=ring title=\"worst pixel\" style=\"left:" +
               fmt("%.4f", 100.0 * (m.worst_x + 0.5) / w) +
               "%;top:" + fmt("%.4f", 100.0 * (m.worst_y + 0.5) / image_h) + "%\"></span>";
    }

    std::string figure(const char* file, const char* caption, int image_h, const char* id) const {
        return std::string("<figure><a class=pic href=\"") + file + "\"><img id=" + id + " src=\"" +
               file + "\" width=" + std::to_string(w) + " height=" + std::to_string(image_h) +
               " alt=\"" + caption + "\">" + ring(image_h) + "</a><figcaption>" + caption +
               " — <code>" + file + "</code></figcaption></figure>";
    }

    void images() {
        out += "<section id=images><h2>Kernel and reference</h2><div class=pair>";
        out += figure("kernel.png", "Kernel (OpenCL, float)", h, "img-kernel");
        out += figure("reference.png", "Reference (scalar C++, double)", h, "img-reference");
        out +=
            "</div><p class=dim>sRGB 8-bit previews; the linear float images are "
            "<a href=\"kernel.exr\">kernel.exr</a> and <a "
            "href=\"reference.exr\">reference.exr</a>. "
            "The ring marks the worst pixel.</p></section>\n";
    }

    void heatmap() {
        out += "<section id=heatmap><h2>Error heatmap</h2><div class=heat>";
        out += figure("error_heatmap.png", "Per-pixel rel, largest over R, G, B", h + kLegendH,
                      "img-heatmap");
        // The legend: the same colour scale as a CSS gradient, decades and the tolerance marked.
        std::string grad;
        for (int i = 0; i <= 24; ++i)
            grad += (i ? "," : "") + css_colour(heatmap_colour(i / 24.0)) + " " +
                    fmt("%.2f", 100.0 * i / 24.0) + "%";
        out += "<div><h3>Legend</h3><div class=scale style=\"background:linear-gradient(to right," +
               grad + ")\">";
        for (int d = static_cast<int>(kLo); d <= static_cast<int>(kHi); ++d)
            out += "<span class=tick style=\"left:" + fmt("%.2f", 100.0 * (d - kLo) / (kHi - kLo)) +
                   "%\">1e" + std::to_string(d) + "</span>";
        if (tol() > 0) {
            const double t = std::clamp(std::log10(tol()), kLo, kHi);
            out += "<span class=tol title=\"tolerance\" style=\"left:" +
                   fmt("%.2f", 100.0 * (t - kLo) / (kHi - kLo)) + "%\"></span>";
        }
        out +=
            "</div><ul class=legend>"
            "<li>Colour is log<sub>10</sub> of the pixel's rel, from <b>1e-7</b> (dark blue) "
            "through green and yellow to <b>1e-1</b> (red); smaller values are dark blue, "
            "larger ones red.</li>"
            "<li>Dark grey: pixels no triangle covers (the reference's coverage).</li>"
            "<li>The strip under the image repeats this scale with the decades marked; the "
            "white tick through it, like the white line on the scale above, is the tolerance " +
            sci(tol()) +
            ".</li>"
            "<li>Colours right of the tolerance mark are failing pixels.</li></ul></div></div>"
            "</section>\n";
    }

    void summary() {
        out += "<section id=summary><h2>Summary</h2>";
        if (!in.summary.is_object())
            out +=
                "<p class=dim>From the metrics (no <code>--json</code> summary was passed to the "
                "report).</p>";
        static const std::pair<const char*, const char*> known[] = {
            {"pass", "result"},
            {"scene", "scene"},
            {"device", "device"},
            {"rel_tol", "tolerance (rel)"},
            {"max_rel_err", "max rel"},
            {"worst_pixel", "worst pixel [x, y]"},
            {"mean_rel_err", "mean rel"},
            {"max_abs_err", "max abs"},
            {"rmse", "RMSE"},
            {"psnr_db", "PSNR (dB)"},
            {"failing_pixels", "failing pixels"},
            {"pixels", "pixels"},
            {"covered", "covered"},
            {"max_reference_value", "max reference value"},
            {"raster_ms", "raster (ms)"},
            {"kernel_ms", "kernel (ms)"},
            {"reference_ms", "reference (ms)"},
        };
        std::set<std::string> shown{"approximations"};
        out += "<table class=kv>";
        for (const auto& [key, label] : known) {
            if (!s.contains(key)) continue;
            shown.insert(key);
            out += "<tr><th>" + std::string(label) + "</th><td>" + render_json(s[key], key) +
                   "</td></tr>";
        }
        if (s.contains("failing_pixels") && s["failing_pixels"].is_number() &&
            s.contains("covered") && s["covered"].is_number() && s["covered"].get<double>() > 0)
            out += "<tr><th>failing / covered</th><td>" +
                   fmt("%.3f",
                       100.0 * s["failing_pixels"].get<double>() / s["covered"].get<double>()) +
                   "%</td></tr>";
        out += "</table>";
        std::string rest;
        for (const auto& [key, v] : s.items())
            if (!shown.count(key))
                rest += "<tr><th>" + html_escape(key) + "</th><td>" + render_json(v, key) +
                        "</td></tr>";
        if (!rest.empty()) out += "<h3>Other fields</h3><table class=kv>" + rest + "</table>";
        if (in.scene)
            out += "<p class=dim>Scene: " + std::to_string(in.scene->triangles.size()) +
                   " triangles, " + std::to_string(in.scene->materials.size()) + " materials, " +
                   std::to_string(in.scene->lights.size()) + " lights.</p>";
        out += "</section>\n";
    }

    void histogram() {
        const auto counts = rel_histogram(rel, r.covered);
        size_t top = 1;
        for (size_t c : counts) top = std::max(top, c);
        size_t total = 0;
        for (size_t c : counts) total += c;
        const double t = tol();
        out +=
            "<section id=histogram><h2>Error histogram</h2>"
            "<p class=dim>Pixels by their rel (largest over R, G, B), one bar per decade.</p>"
            "<div class=hist>";
        for (size_t b = 0; b < kRelHistogramBuckets; ++b) {
            std::string label, colour, tag;
            if (b == 0)
                label = "&lt; 1e-7";
            else if (b < 7)
                label = "1e" + std::to_string(static_cast<int>(b) - 8) + " … 1e" +
                        std::to_string(static_cast<int>(b) - 7);
            else if (b == 7)
                label = "≥ 1e-1";
            else
                label = "uncovered";
            if (b < 8) {
                const double mid = b == 0 ? kLo - 0.5 : b == 7 ? kHi + 0.5 : kLo + (b - 1) + 0.5;
                colour = css_colour(heatmap_colour((mid - kLo) / (kHi - kLo)));
                const double lower = b == 0 ? 0.0 : kDecades[b - 1];
                const double upper = b == 7 ? INFINITY : kDecades[b];
                if (b > 0 && lower > t)
                    tag = "<span class=tag>above tolerance</span>";
                else if (lower <= t && t < upper)
                    tag = "<span class=tag>holds the tolerance</span>";
            } else {
                colour = css_colour(glm::vec3(0.08f));
            }
            out += "<div class=lab data-bucket=" + std::to_string(b) + ">" + label + tag +
                   "</div>"
                   "<div><div class=bar style=\"width:" +
                   fmt("%.3f", 100.0 * static_cast<double>(counts[b]) / static_cast<double>(top)) +
                   "%;background:" + colour +
                   "\"></div></div><div class=n data-count=" + std::to_string(counts[b]) + ">" +
                   std::to_string(counts[b]) + "</div><div class=\"n dim\">" +
                   percent(counts[b], total) + "</div>";
        }
        out += "</div>";
        size_t mismatched = 0;
        if (k.covered.size() == r.covered.size())
            for (size_t p = 0; p < r.covered.size(); ++p)
                if (bool(k.covered[p]) != bool(r.covered[p])) ++mismatched;
        out +=
            "<p class=dim>" + std::to_string(total) + " pixels; " + std::to_string(mismatched) +
            " covered by only one of kernel and reference (each a failing pixel).</p></section>\n";
    }

    std::string rgb_cell(float r0, float g0, float b0) const {
        return "<span class=sw style=\"background:" + css_colour({r0, g0, b0}) + "\"></span>" +
               num(r0) + ", " + num(g0) + ", " + num(b0);
    }

    void worst_pixels() {
        constexpr size_t kRows = 20;
        std::vector<std::uint32_t> idx;
        for (size_t p = 0; p < pixels; ++p)
            if (covered(p)) idx.push_back(static_cast<std::uint32_t>(p));
        auto key = [&](std::uint32_t p) {
            const double v = rel_at(p);
            return std::isnan(v) ? INFINITY : v;
        };
        const size_t n = std::min(kRows, idx.size());
        std::partial_sort(idx.begin(), idx.begin() + static_cast<std::ptrdiff_t>(n), idx.end(),
                          [&](std::uint32_t a, std::uint32_t b) {
                              const double ka = key(a), kb = key(b);
                              return ka != kb ? ka > kb : a < b;
                          });
        out += "<section id=worst><h2>Worst pixels</h2><p class=dim>The " + std::to_string(n) +
               " covered pixels of largest rel; red where above the tolerance.</p>"
               "<table class=grid id=worst-table><tr><th>#</th><th>x</th><th>y</th><th>rel</th>"
               "<th>triangle</th><th class=l>material</th><th class=l>kernel RGB</th>"
               "<th class=l>reference RGB</th></tr>";
        for (size_t i = 0; i < n; ++i) {
            const size_t p = idx[i];
            const int x = static_cast<int>(p % static_cast<size_t>(w));
            const int y = static_cast<int>(p / static_cast<size_t>(w));
            std::uint32_t prim = VisibilityBuffer::kMiss;
            std::string tri = "—", mat = "—";
            if (triangle_of(p, prim)) {
                tri = prim == VisibilityBuffer::kMiss ? "— (miss)" : std::to_string(prim);
                mat = material_of(prim);
            }
            const double v = rel_at(p);
            const bool over = !(v <= tol());
            std::string kc = p * 3 + 2 < k.rgb.size()
                                 ? rgb_cell(k.rgb[p * 3], k.rgb[p * 3 + 1], k.rgb[p * 3 + 2])
                                 : "—";
            std::string rc = p * 3 + 2 < r.rgb.size()
                                 ? rgb_cell(static_cast<float>(r.rgb[p * 3]),
                                            static_cast<float>(r.rgb[p * 3 + 1]),
                                            static_cast<float>(r.rgb[p * 3 + 2]))
                                 : "—";
            out += "<tr class=\"" + std::string(over ? "over" : "") +
                   "\" data-x=" + std::to_string(x) + " data-y=" + std::to_string(y) + "><td>" +
                   std::to_string(i + 1) + "</td><td>" + std::to_string(x) + "</td><td>" +
                   std::to_string(y) + "</td><td class=rel>" + sci(v) + "</td><td class=tri>" +
                   tri + "</td><td class=\"l mat\">" + mat + "</td><td class=l>" + kc +
                   "</td><td class=l>" + rc + "</td></tr>";
        }
        out += "</table></section>\n";
    }

    void approximations() {
        out += "<section id=approximations><h2>Approximations</h2>";
        if (s.contains("approximations") && s["approximations"].is_object() &&
            !s["approximations"].empty()) {
            out +=
                "<p class=dim>Each approximation against the exact model (SPEC §6); pass/fail "
                "above compares the kernels with the reference evaluating the same "
                "approximation.</p>";
            // SPEC §6's fields first, scalars before nested blocks, the rest as they come.
            static const char* first[] = {"method", "pixels", "mean_rel_err", "p99_rel_err",
                                          "visibility_mismatch"};
            for (const auto& [kind, block] : s["approximations"].items()) {
                out += "<div class=approx data-kind=\"" + html_escape(kind) + "\"><h3>" +
                       html_escape(kind) + "</h3>";
                if (!block.is_object() || block.empty()) {
                    out += render_json(block, kind) + "</div>";
                    continue;
                }
                std::vector<std::string> keys;
                for (const char* f : first)
                    if (block.contains(f)) keys.push_back(f);
                for (int nested = 0; nested < 2; ++nested)
                    for (const auto& [key, v] : block.items())
                        if (v.is_structured() == bool(nested) &&
                            std::find(keys.begin(), keys.end(), key) == keys.end())
                            keys.push_back(key);
                out += "<table class=kv>";
                for (const auto& key : keys)
                    out += "<tr><th>" + html_escape(key) + "</th><td>" +
                           render_json(block[key], key) + "</td></tr>";
                out += "</table></div>";
            }
        } else {
            out += "<p class=dim>The summary reports no approximations.</p>";
        }
        out += "</section>\n";
    }

    std::string build() {
        head();
        verdict();
        images();
        heatmap();
        out += "<div class=cols>";
        summary();
        histogram();
        out += "</div>\n";
        worst_pixels();
        approximations();
        out +=
            "<p class=dim>Written by <code>clshade validate --report</code>. A static page: "
            "everything it shows is in this folder.</p>\n<script>";
        out += kScript;
        out += "</script>\n</body>\n</html>\n";
        return std::move(out);
    }
};

}  // namespace

std::string html_report(const ReportInputs& in, const std::vector<double>& rel_map) {
    return Page(in, rel_map).build();
}

void write_html_report(const std::string& dir, const ReportInputs& in,
                       const std::vector<double>& rel_map) {
    write_file_atomically((std::filesystem::path(dir) / "index.html").string(),
                          html_report(in, rel_map));
}

}  // namespace clshade
