// `validate --report DIR` writes DIR/index.html (host/validate/html_report.h): the worst-pixel
// table, the histogram and the escaping on hand-made inputs, then the real binary's page loaded
// in a headless Chromium with every image decoded.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "host/validate/html_report.h"
#include "host/validate/metrics.h"
#include "tests/support/process.h"

namespace clshade {
namespace {

using testing::file_exists;
using testing::read_file;
using testing::run_command;
using testing::TempDir;

std::string q(const std::string& s) { return "'" + s + "'"; }

size_t count_of(const std::string& hay, const std::string& needle) {
    size_t n = 0;
    for (size_t at = hay.find(needle); at != std::string::npos; at = hay.find(needle, at + 1)) ++n;
    return n;
}

// The text between the first `from` and the next `to` after it ("" when absent).
std::string between(const std::string& s, const std::string& from, const std::string& to) {
    size_t a = s.find(from);
    if (a == std::string::npos) return "";
    size_t b = s.find(to, a + from.size());
    return s.substr(a, b == std::string::npos ? std::string::npos : b - a);
}

bool valid_utf8(const std::string& s) {
    for (size_t i = 0; i < s.size();) {
        const unsigned char b = static_cast<unsigned char>(s[i]);
        size_t n = b < 0x80 ? 1 : (b >> 5) == 6 ? 2 : (b >> 4) == 14 ? 3 : (b >> 3) == 30 ? 4 : 0;
        if (n == 0 || i + n > s.size()) return false;
        for (size_t k = 1; k < n; ++k)
            if ((static_cast<unsigned char>(s[i + k]) >> 6) != 2) return false;
        if (n == 2 && b < 0xC2) return false;  // overlong
        i += n;
    }
    return true;
}

// --- unit level: a 4×3 frame built by hand ----------------------------------------------------

// Reference 1.0 everywhere it covers, kernel 1 + e: rel = e (to float precision), one value in
// the middle of each decade so the histogram's counts are known. Pixel 11 (3, 2) is uncovered;
// pixel 10 (2, 2) is the worst (rel ≈ 2).
struct Frame {
    ShadedImage kernel;
    reference::Image ref;
    Scene scene;
    VisibilityBuffer vis;
    ValidationMetrics metrics;
    std::vector<double> rel;

    Frame() {
        const double e[12] = {0, 0, 3e-7, 3e-6, 3e-5, 3e-4, 3e-3, 3e-3, 3e-2, 0.5, 2.0, 0};
        kernel.width = ref.width = vis.width = 4;
        kernel.height = ref.height = vis.height = 3;
        for (int p = 0; p < 12; ++p) {
            const bool cov = p != 11;
            kernel.covered.push_back(cov);
            ref.covered.push_back(cov);
            for (int c = 0; c < 3; ++c) {
                ref.rgb.push_back(cov ? 1.0 : 0.0);
                kernel.rgb.push_back(cov ? static_cast<float>(1.0 + e[p]) : 0.0f);
            }
        }
        kernel.rgb[10 * 3 + 1] = 0.25f;  // the worst pixel's green is off the other way
        // Materials: 0 default, 1 plain, 2 needs HTML escaping, 3 is not valid UTF-8.
        scene.materials.resize(4);
        scene.materials[1].name = "plain";
        scene.materials[2].name = "<b>&\"x\"";
        scene.materials[3].name = std::string("bad\xff\xfe name \xc3\x28");
        for (std::uint32_t t = 0; t < 8; ++t) scene.triangles.push_back({{0, 0, 0}, {0, 0, 0}, 1});
        scene.triangles[5].material = 2;
        scene.triangles[6].material = 3;
        scene.triangles[7].material = 99;  // out of range: must not be read
        scene.path = "scenes/<hand made>.json";
        vis.prim.assign(12, 0);
        vis.prim[7] = VisibilityBuffer::kMiss;
        vis.prim[8] = 7;
        vis.prim[9] = 6;
        vis.prim[10] = 5;
        vis.prim[11] = VisibilityBuffer::kMiss;
        metrics = compare_images(kernel, ref, 1e-3);
        rel = relative_error_map(kernel, ref);
    }

    ReportInputs inputs(bool with_scene = true) const {
        ReportInputs in;
        in.kernel = &kernel;
        in.reference = &ref;
        in.metrics = &metrics;
        if (with_scene) {
            in.scene = &scene;
            in.vis = &vis;
        }
        return in;
    }
};

// The worst-pixel table's rows, in order.
std::vector<std::string> worst_rows(const std::string& html) {
    std::string table = between(html, "id=worst-table", "</table>");
    std::vector<std::string> rows;
    for (size_t at = table.find("<tr class="); at != std::string::npos;
         at = table.find("<tr class=", at + 1))
        rows.push_back(table.substr(at, table.find("</tr>", at) - at));
    return rows;
}

TEST(HtmlReport, EscapesMarkupAndInvalidUtf8) {
    EXPECT_EQ(html_escape("<b>&\"x\""), "&lt;b&gt;&amp;&quot;x&quot;");
    EXPECT_EQ(html_escape("it's"), "it&#39;s");
    EXPECT_EQ(html_escape("a\xff"
                          "b"),
              "a\\xFFb");
    EXPECT_EQ(html_escape("\xe2\x82"), "\\xE2\\x82");                    // truncated sequence
    EXPECT_EQ(html_escape("\xc0\xaf"), "\\xC0\\xAF");                    // overlong '/'
    EXPECT_EQ(html_escape("\xed\xa0\x80"), "\\xED\\xA0\\x80");           // a UTF-16 surrogate
    EXPECT_EQ(html_escape("\xf4\x90\x80\x80"), "\\xF4\\x90\\x80\\x80");  // beyond U+10FFFF
    EXPECT_EQ(html_escape(std::string("n\0l\x01\x7f", 5)), "n\\x00l\\x01\\x7F");
    EXPECT_EQ(html_escape("\xc2\x85"), "\\xC2\\x85");                    // C1 control
    const std::string ok = "caf\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80";  // café € 😀
    EXPECT_EQ(html_escape(ok), ok);
    // Every byte string comes out as valid UTF-8.
    std::string all;
    for (int b = 0; b < 256; ++b) all += static_cast<char>(b);
    EXPECT_TRUE(valid_utf8(html_escape(all)));
}

TEST(HtmlReport, HistogramCountsDecades) {
    Frame f;
    const auto counts = rel_histogram(f.rel, f.ref.covered);
    const std::array<size_t, kRelHistogramBuckets> want = {2, 1, 1, 1, 1, 2, 1, 2, 1};
    EXPECT_EQ(counts, want);
    // Exact decade values fall in the bucket they open; NaN and ∞ in the last one.
    std::vector<double> rel = {0, 1e-7, 1e-6, 1e-1, INFINITY, NAN, 5};
    std::vector<unsigned char> cov = {1, 1, 1, 1, 1, 1, 0};
    const std::array<size_t, kRelHistogramBuckets> want2 = {1, 1, 1, 0, 0, 0, 0, 3, 1};
    EXPECT_EQ(rel_histogram(rel, cov), want2);

    // The page shows the same counts, in bucket order.
    const std::string html = html_report(f.inputs(), f.rel);
    const std::string hist = between(html, "id=histogram", "</section>");
    std::regex re("data-count=(\\d+)");
    std::vector<size_t> shown;
    for (auto it = std::sregex_iterator(hist.begin(), hist.end(), re); it != std::sregex_iterator();
         ++it)
        shown.push_back(std::stoul((*it)[1]));
    EXPECT_EQ(shown, std::vector<size_t>(want.begin(), want.end()));
    EXPECT_NE(hist.find("uncovered"), std::string::npos);
}

TEST(HtmlReport, WorstPixelTableNamesTriangleAndMaterial) {
    Frame f;
    ASSERT_EQ(f.metrics.worst_x, 2);
    ASSERT_EQ(f.metrics.worst_y, 2);
    const std::string html = html_report(f.inputs(), f.rel);
    const auto rows = worst_rows(html);
    ASSERT_EQ(rows.size(), 11u);  // every covered pixel, fewer than 20
    // Worst first: (2, 2), rel 2 (red and blue 3 against 1; green 0.25, rel 0.75), triangle 5.
    EXPECT_NE(rows[0].find("data-x=2 data-y=2"), std::string::npos) << rows[0];
    EXPECT_NE(rows[0].find("<td class=tri>5</td>"), std::string::npos) << rows[0];
    EXPECT_NE(rows[0].find("&lt;b&gt;&amp;&quot;x&quot;"), std::string::npos) << rows[0];
    EXPECT_NE(rows[0].find("2.000e+00"), std::string::npos) << rows[0];
    EXPECT_NE(rows[0].find("class=\"over\""), std::string::npos);
    EXPECT_NE(rows[0].find("0.25"), std::string::npos);  // the kernel's green
    // Second: (1, 2), rel 0.5, triangle 6, the invalid-UTF-8 name with its bytes shown.
    EXPECT_NE(rows[1].find("data-x=1 data-y=2"), std::string::npos) << rows[1];
    EXPECT_NE(rows[1].find("<td class=tri>6</td>"), std::string::npos);
    EXPECT_NE(rows[1].find("bad\\xFF\\xFE name \\xC3("), std::string::npos) << rows[1];
    // Third: (0, 2), triangle 7 whose material index is out of range.
    EXPECT_NE(rows[2].find("data-x=0 data-y=2"), std::string::npos) << rows[2];
    EXPECT_NE(rows[2].find("out of range"), std::string::npos) << rows[2];
    // The two rel 3e-3 pixels tie and go in pixel order: (2, 1), then (3, 1), a miss.
    EXPECT_NE(rows[3].find("data-x=2 data-y=1"), std::string::npos) << rows[3];
    EXPECT_NE(rows[4].find("data-x=3 data-y=1"), std::string::npos) << rows[4];
    EXPECT_NE(rows[4].find("(miss)"), std::string::npos) << rows[4];
    EXPECT_NE(rows[5].find("plain"), std::string::npos) << rows[5];
    // Nothing raw from the scene reaches the page; the page is valid UTF-8.
    EXPECT_EQ(html.find("<b>&"), std::string::npos);
    EXPECT_EQ(html.find("<hand made>"), std::string::npos);
    EXPECT_NE(html.find("scenes/&lt;hand made&gt;.json"), std::string::npos);
    EXPECT_TRUE(valid_utf8(html));
    // Self-contained: no network, the three PNGs by relative name, the load marker's script.
    EXPECT_EQ(html.find("http://"), std::string::npos);
    EXPECT_EQ(html.find("https://"), std::string::npos);
    EXPECT_EQ(count_of(html, "<img "), 3u);
    for (const char* src :
         {"src=\"kernel.png\"", "src=\"reference.png\"", "src=\"error_heatmap.png\""})
        EXPECT_NE(html.find(src), std::string::npos) << src;
    EXPECT_NE(html.find("images-loaded"), std::string::npos);
    EXPECT_NE(html.find(">FAIL<"), std::string::npos);
    EXPECT_NE(html.find("From the metrics"), std::string::npos);
}

TEST(HtmlReport, WithoutSceneOrVisibilityShowsDashes) {
    Frame f;
    const std::string html = html_report(f.inputs(false), f.rel);
    const auto rows = worst_rows(html);
    ASSERT_FALSE(rows.empty());
    EXPECT_NE(rows[0].find("<td class=tri>—</td>"), std::string::npos) << rows[0];
    EXPECT_NE(rows[0].find("<td class=\"l mat\">—</td>"), std::string::npos) << rows[0];
    // A visibility buffer of another size is not indexed either.
    ReportInputs in = f.inputs();
    VisibilityBuffer small = f.vis;
    small.width = 2;
    small.prim.resize(6);
    in.vis = &small;
    EXPECT_NE(worst_rows(html_report(in, f.rel))[0].find("<td class=tri>—</td>"),
              std::string::npos);
    // A short rel map is read as zeros, not past its end.
    std::vector<double> short_rel(f.rel.begin(), f.rel.begin() + 5);
    EXPECT_FALSE(html_report(f.inputs(), short_rel).empty());
}

TEST(HtmlReport, TableHoldsTheTwentyWorst) {
    ShadedImage k;
    reference::Image r;
    k.width = r.width = 30;
    k.height = r.height = 30;
    for (int p = 0; p < 900; ++p) {
        k.covered.push_back(1);
        r.covered.push_back(1);
        for (int c = 0; c < 3; ++c) {
            r.rgb.push_back(1.0);
            k.rgb.push_back(1.0f + 1e-4f * static_cast<float>(p % 97));
        }
    }
    ValidationMetrics m = compare_images(k, r, 1e-3);
    ReportInputs in;
    in.kernel = &k;
    in.reference = &r;
    in.metrics = &m;
    const auto rel = relative_error_map(k, r);
    const auto rows = worst_rows(html_report(in, rel));
    ASSERT_EQ(rows.size(), 20u);
    // p % 97 == 96 at p = 96, 193, …: the first row is pixel 96 = (6, 3).
    EXPECT_NE(rows[0].find("data-x=6 data-y=3"), std::string::npos) << rows[0];
}

TEST(HtmlReport, SummaryAndApproximationsRenderGenerically) {
    Frame f;
    ReportInputs in = f.inputs();
    in.summary = metrics_json(f.metrics);
    in.summary["scene"] = "<script>alert(1)</script>";
    in.summary["device"] = std::string("gpu \xff");  // not UTF-8: must not throw
    in.summary["raster_ms"] = 1.5;
    in.summary["kernel_ms"] = 2.25;
    in.summary["reference_ms"] = 40.0;
    in.summary["approximations"] = {
        {"environment",
         {{"method", "sh9"},
          {"pixels", 11},
          {"mean_rel_err", 1.25e-3},
          {"p99_rel_err", 4.5e-3},
          {"buckets",
           {{"diffuse", {{"mean_rel_err", 2e-4}, {"p99_rel_err", 7e-4}}},
            {"glossy", {{"mean_rel_err", 3e-2}}}}}}},
        {"shadows",
         {{"method", "shadow-map"},
          {"pixels", 11},
          {"mean_rel_err", 0.0},
          {"p99_rel_err", 0.0},
          {"visibility_mismatch", 0.0125}}}};
    in.summary["fast_environment"] = {{"method", "sh9"}, {"kernel_ms", 0.5}};
    const std::string html = html_report(in, f.rel);
    EXPECT_EQ(html.find("<script>alert"), std::string::npos);
    EXPECT_NE(html.find("&lt;script&gt;alert(1)&lt;/script&gt;"), std::string::npos);
    EXPECT_NE(html.find("gpu \\xFF"), std::string::npos);
    EXPECT_EQ(html.find("From the metrics"), std::string::npos);
    const std::string summary = between(html, "id=summary", "</section>");
    for (const char* s : {"max rel", "mean rel", "RMSE", "PSNR", "failing pixels", "tolerance",
                          "raster (ms)", "2.25", "40", "fast_environment"})
        EXPECT_NE(summary.find(s), std::string::npos) << s;
    const std::string approx = between(html, "id=approximations", "</section>");
    for (const char* s : {"data-kind=\"environment\"", "data-kind=\"shadows\"", "sh9", "shadow-map",
                          "mean_rel_err", "p99_rel_err", "1.250e-03", "4.500e-03", "diffuse",
                          "glossy", "7.000e-04", "visibility_mismatch", "0.0125"})
        EXPECT_NE(approx.find(s), std::string::npos) << s;
    EXPECT_TRUE(valid_utf8(html));
}

TEST(HtmlReport, WriteReportWritesIndexHtml) {
    Frame f;
    TempDir dir;
    write_report(dir.file("r"), f.inputs());
    const std::string html = read_file(dir.file("r/index.html"));
    EXPECT_NE(html.find("<!DOCTYPE html>"), std::string::npos);
    EXPECT_NE(html.find("</html>"), std::string::npos);
    EXPECT_EQ(worst_rows(html).size(), 11u);
    // Written atomically: no temporary left beside it.
    for (const auto& e : std::filesystem::directory_iterator(dir.file("r")))
        EXPECT_EQ(e.path().filename().string().find("clshade-tmp"), std::string::npos) << e.path();
}

// --- end to end: the binary's report in a real browser ------------------------------------------

const std::string kBin = CLSHADE_BINARY;
const std::string kSource = CLSHADE_SOURCE_DIR;

bool have_chromium() { return run_command("command -v chromium").status == 0; }

// Headless Chromium on file://DIR/index.html, with `args` (--dump-dom or --screenshot=…).
testing::ProcessResult chromium(const TempDir& dir, const std::string& page,
                                const std::string& args) {
    return run_command(
        "timeout 60 chromium --headless --no-sandbox --disable-gpu "
        "--no-first-run --no-default-browser-check --disable-extensions "
        "--allow-file-access-from-files --user-data-dir=" +
        q(dir.file("chromium-profile")) + " --virtual-time-budget=5000 " + args + " " +
        q("file://" + page));
}

TEST(HtmlReportBrowser, LectureSpheresPageLoadsEveryImage) {
    ASSERT_TRUE(have_chromium())
        << "chromium is not installed: run scripts/setup.sh (it installs Debian's chromium, which "
           "this test uses to load the report page headless)";
    TempDir dir;
    const std::string report = dir.file("report");
    auto r = run_command(kBin + " validate " + q(kSource + "/examples/lecture_spheres.json") +
                         " --width 160 --height 90 --report " + q(report));
    ASSERT_EQ(r.status, 0) << r.out << r.err;
    const std::string page = report + "/index.html";
    ASSERT_TRUE(file_exists(page));
    const std::string html = read_file(page);
    const size_t images = count_of(html, "<img ");
    EXPECT_EQ(images, 3u);
    // The command passes the scene and the visibility buffer: the worst pixel has a material.
    const auto rows = worst_rows(html);
    ASSERT_EQ(rows.size(), 20u);
    EXPECT_NE(rows[0].find("red ns "), std::string::npos) << rows[0];

    auto dom = chromium(dir, page, "--dump-dom");
    ASSERT_EQ(dom.status, 0) << dom.err;
    std::smatch m;
    ASSERT_TRUE(std::regex_search(dom.out, m,
                                  std::regex("id=\"images-loaded\"[^>]*data-loaded=\"(\\d+)\"[^>]*"
                                             "data-failed=\"(\\d+)\"")))
        << "no load marker in the rendered DOM:\n"
        << dom.out.substr(0, 2000) << dom.err;
    EXPECT_EQ(std::stoul(m[1]), images);
    EXPECT_EQ(std::stoul(m[2]), 0u);
    EXPECT_NE(dom.out.find("Worst pixels"), std::string::npos);

    const std::string shot = dir.file("screenshot.png");
    auto s = chromium(dir, page, "--window-size=1400,1000 --screenshot=" + q(shot));
    ASSERT_EQ(s.status, 0) << s.err;
    ASSERT_TRUE(file_exists(shot)) << s.err;
    EXPECT_GT(read_file(shot).size(), 10000u);
    if (const char* keep = std::getenv("CLSHADE_REPORT_SCREENSHOT"))  // for a person to look at
        std::filesystem::copy_file(shot, keep, std::filesystem::copy_options::overwrite_existing);
}

}  // namespace
}  // namespace clshade
