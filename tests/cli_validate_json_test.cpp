// `clshade validate --json --report DIR` end to end: every number of the JSON object is
// recomputed by hand from the two images the report writes (DIR/kernel.exr, DIR/reference.exr),
// with SPEC §6's formula written out here, not taken from host/validate.
//
// kernel.exr holds the kernel's floats exactly (float EXR, lossless zip). reference.exr holds the
// double-precision reference rounded to the nearest float, q = r(1 + ε) with |ε| ≤ u = 2^-24, so a
// number recomputed from q is not bit-equal to the one validate computed from r; the test allows
// exactly the difference that rounding can make (derived at `rounding_bound`), nothing more.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "tests/support/process.h"

namespace clshade {
namespace {

using testing::run_command;
using testing::TempDir;

const std::string kBin = CLSHADE_BINARY;
constexpr double kU = 0x1p-24;  // unit roundoff of float: |float(r) − r| ≤ kU·|r|

std::string q(const std::string& s) { return "'" + s + "'"; }

struct Rgba {
    int width = 0, height = 0;
    std::vector<float> rgb;
    std::vector<bool> covered;  // A == 1
};

Rgba read_exr(const std::string& path) {
    Rgba img;
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
        ADD_FAILURE() << "cannot open " << path << ": " << OIIO::geterror();
        return img;
    }
    const OIIO::ImageSpec& spec = in->spec();
    EXPECT_EQ(spec.format, OIIO::TypeDesc::FLOAT) << path << " is not a float EXR";
    const auto& names = spec.channelnames;
    auto index = [&](const char* n) {
        auto it = std::find(names.begin(), names.end(), n);
        EXPECT_NE(it, names.end()) << path << " has no channel " << n;
        return static_cast<int>(it - names.begin());
    };
    const int R = index("R"), G = index("G"), B = index("B"), A = index("A");
    const int nch = spec.nchannels;
    std::vector<float> px(static_cast<size_t>(spec.width) * spec.height * nch);
    EXPECT_TRUE(in->read_image(0, 0, 0, nch, OIIO::TypeDesc::FLOAT, px.data())) << in->geterror();
    img.width = spec.width;
    img.height = spec.height;
    for (size_t p = 0; p < static_cast<size_t>(spec.width) * spec.height; ++p) {
        for (int c : {R, G, B}) img.rgb.push_back(px[p * nch + c]);
        const float a = px[p * nch + A];
        EXPECT_TRUE(a == 0.0f || a == 1.0f) << path << " pixel " << p << " A = " << a;
        img.covered.push_back(a == 1.0f);
    }
    return img;
}

// rel recomputed from the float-rounded reference q instead of r. With q = r(1+ε), |ε| ≤ u:
//   | |k−q| − |k−r| | ≤ u|r|, and the denominator max(|q|, 1e-3·max_q) is within a factor
//   (1 ± u) of max(|r|, 1e-3·max_r) (rounding is monotonic, so max_q = float(max_r)), hence
//   |rel_q − rel_r| ≤ u|r|/denom + rel·u/(1−u) ≤ (u/(1−u))·(1 + rel) < 2u·(1 + rel).
// The same bound holds for the largest rel and for the mean of rels (both 1-Lipschitz).
double rounding_bound(double rel) { return 2 * kU * (1 + rel) + 1e-15; }

struct Recomputed {
    size_t pixels = 0, covered = 0, failing = 0, mismatched = 0;
    double max_r = 0, max_rel = 0, mean_rel = 0, max_abs = 0, rmse = 0;
    int worst_x = -1, worst_y = -1;
    std::vector<double> pixel_rel;  // per pixel, the largest rel over R, G, B (−1: uncovered)
};

// SPEC §6 written out: rel = |k − r| / max(|r|, 1e-3 · max_r) per covered pixel and channel.
Recomputed recompute(const Rgba& k, const Rgba& r) {
    Recomputed m;
    m.pixels = static_cast<size_t>(r.width) * r.height;
    for (size_t p = 0; p < m.pixels; ++p)
        if (r.covered[p])
            for (int c = 0; c < 3; ++c)
                m.max_r = std::max(m.max_r, std::abs(double(r.rgb[p * 3 + c])));
    const double floor = 1e-3 * m.max_r;
    double sum_rel = 0, sum_sq = 0;
    m.pixel_rel.assign(m.pixels, -1.0);
    for (size_t p = 0; p < m.pixels; ++p) {
        if (k.covered[p] != r.covered[p]) ++m.mismatched;
        if (!r.covered[p]) continue;
        ++m.covered;
        double worst_here = 0;
        for (int c = 0; c < 3; ++c) {
            const double kv = k.rgb[p * 3 + c], rv = r.rgb[p * 3 + c];
            const double abs_err = std::abs(kv - rv);
            const double rel = abs_err / std::max(std::abs(rv), floor);
            sum_rel += rel;
            sum_sq += abs_err * abs_err;
            m.max_abs = std::max(m.max_abs, abs_err);
            worst_here = std::max(worst_here, rel);
        }
        m.pixel_rel[p] = worst_here;
        if (worst_here > m.max_rel || m.worst_x < 0) {
            m.max_rel = worst_here;
            m.worst_x = static_cast<int>(p % r.width);
            m.worst_y = static_cast<int>(p / r.width);
        }
    }
    m.mean_rel = sum_rel / (3.0 * m.covered);
    m.rmse = std::sqrt(sum_sq / (3.0 * m.covered));
    return m;
}

// 8×6 pixels: a quad facing the camera that covers the middle of the frame, one point light.
// A sharp highlight (Ns 200) spreads the kernel's float errors over the pixels (N·vH's rounding
// amplified by Ns where specular dominates, float rounding where diffuse does), so that a
// tolerance can fall between pixels.
std::string write_scene(const TempDir& dir) {
    dir.write("quad.obj",
              "mtllib quad.mtl\nusemtl m\n"
              "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvn 0 0 1\n"
              "f 1//1 2//1 3//1 4//1\n");
    dir.write("quad.mtl", "newmtl m\nKa 0.1 0.1 0.1\nKd 0.4 0.3 0.2\nKs 0.6 0.6 0.6\nNs 200\n");
    return dir.write("scene.json", R"({
  "camera": {"position": [0, 0, 3], "look_at": [0, 0, 0], "fov_y_deg": 50, "width": 8, "height": 6},
  "meshes": [{"obj": "quad.obj"}],
  "ambient": 0.05,
  "background": [0.2, 0.1, 0.05],
  "lights": [{"type": "point", "position": [0.7, 0.4, 1.5], "intensity": [4, 3, 2]}]
}
)");
}

struct ValidateRun {
    nlohmann::json j;
    Recomputed m;
    int status = -1;
};

ValidateRun validate(const TempDir& dir, const std::string& scene, const std::string& report,
                     const std::string& extra) {
    ValidateRun run;
    const auto r = run_command(kBin + " validate " + q(scene) + " --json --report " +
                               q(dir.file(report)) + extra);
    run.status = r.status;
    EXPECT_TRUE(r.status == 0 || r.status == 1) << r.err;
    try {
        run.j = nlohmann::json::parse(r.out);
    } catch (const std::exception& e) {
        ADD_FAILURE() << "validate --json printed no JSON object: " << e.what() << "\n"
                      << r.out << r.err;
        return run;
    }
    const Rgba k = read_exr(dir.file(report + "/kernel.exr"));
    const Rgba ref = read_exr(dir.file(report + "/reference.exr"));
    EXPECT_EQ(k.width, 8);
    EXPECT_EQ(k.height, 6);
    EXPECT_EQ(ref.width, k.width);
    EXPECT_EQ(ref.height, k.height);
    if (k.rgb.size() == ref.rgb.size() && !k.rgb.empty()) run.m = recompute(k, ref);
    return run;
}

// Checks every number of the JSON object against the recomputation at tolerance `tol`.
void expect_json_matches(const ValidateRun& run, double tol) {
    const nlohmann::json& j = run.j;
    const Recomputed& m = run.m;
    ASSERT_GT(m.covered, 0u);
    for (const char* key : {"pixels", "covered", "max_rel_err", "mean_rel_err", "max_abs_err",
                            "rmse", "psnr_db", "failing_pixels", "worst_pixel", "pass"})
        ASSERT_TRUE(j.contains(key)) << key << " missing from " << j.dump();

    EXPECT_EQ(j["pixels"].get<size_t>(), 48u);
    EXPECT_EQ(m.pixels, 48u);
    EXPECT_EQ(j["covered"].get<size_t>(), m.covered);
    EXPECT_EQ(j["rel_tol"].get<double>(), tol);

    // max_r: float(max_r) is max_q exactly; validate reports the double.
    const double max_r = j["max_reference_value"].get<double>();
    EXPECT_EQ(static_cast<float>(max_r), static_cast<float>(m.max_r));

    const double max_rel = j["max_rel_err"].get<double>();
    EXPECT_NEAR(max_rel, m.max_rel, rounding_bound(m.max_rel));
    const double mean_rel = j["mean_rel_err"].get<double>();
    EXPECT_NEAR(mean_rel, m.mean_rel, rounding_bound(m.mean_rel));
    // Absolute errors move by at most |q − r| ≤ u·|r| ≤ u·max_r per value; so do the largest
    // of them and their root mean square (Minkowski).
    const double abs_bound = kU * m.max_r * (1 + 2 * kU) + 1e-15;
    const double max_abs = j["max_abs_err"].get<double>();
    EXPECT_NEAR(max_abs, m.max_abs, abs_bound);
    const double rmse = j["rmse"].get<double>();
    EXPECT_NEAR(rmse, m.rmse, abs_bound);
    EXPECT_GE(rmse, 0.0);
    // psnr_db = 20·log10(max_r / rmse): consistent with the JSON's own numbers, and within what
    // the recomputed rmse's interval allows.
    if (m.rmse > abs_bound) {
        ASSERT_TRUE(j["psnr_db"].is_number()) << j.dump();
        const double psnr = j["psnr_db"].get<double>();
        EXPECT_NEAR(psnr, 20 * std::log10(max_r / rmse), 1e-9);
        const double lo = 20 * std::log10(m.max_r * (1 - kU) / (m.rmse + abs_bound));
        const double hi = 20 * std::log10(m.max_r * (1 + kU) / (m.rmse - abs_bound));
        EXPECT_GE(psnr, lo - 1e-9);
        EXPECT_LE(psnr, hi + 1e-9);
    }

    // failing_pixels: covered pixels with some rel > tol, plus pixels only one side covers (each
    // pixel once). No pixel may sit within the rounding bound of tol, or the count is unknowable.
    size_t failing = 0;
    for (size_t p = 0; p < m.pixels; ++p) {
        const double rel = m.pixel_rel[p];
        if (rel < 0) continue;
        ASSERT_GT(std::abs(rel - tol), rounding_bound(rel))
            << "pixel " << p << " rel " << rel << " is too close to tol " << tol;
        if (rel > tol) ++failing;
    }
    EXPECT_EQ(m.mismatched, 0u) << "kernel and reference coverage differ";
    EXPECT_EQ(j["failing_pixels"].get<size_t>(), failing + m.mismatched);

    // worst_pixel: the pixel of the largest rel; another pixel may only be named where the two
    // are within rounding of each other.
    ASSERT_TRUE(j["worst_pixel"].is_array() && j["worst_pixel"].size() == 2) << j.dump();
    const int wx = j["worst_pixel"][0].get<int>(), wy = j["worst_pixel"][1].get<int>();
    ASSERT_TRUE(wx >= 0 && wx < 8 && wy >= 0 && wy < 6) << j.dump();
    const double at_worst = m.pixel_rel[size_t(wy) * 8 + size_t(wx)];
    EXPECT_GE(at_worst, m.max_rel - 2 * rounding_bound(m.max_rel))
        << "[" << wx << ", " << wy << "]";
    double runner_up = 0;
    for (size_t p = 0; p < m.pixels; ++p)
        if (p != size_t(m.worst_y) * 8 + size_t(m.worst_x))
            runner_up = std::max(runner_up, m.pixel_rel[p]);
    if (m.max_rel - runner_up > 2 * rounding_bound(m.max_rel)) {
        EXPECT_EQ(wx, m.worst_x);
        EXPECT_EQ(wy, m.worst_y);
    }

    const bool pass = failing + m.mismatched == 0 && m.max_rel <= tol;
    EXPECT_EQ(j["pass"].get<bool>(), pass);
    EXPECT_EQ(run.status, pass ? 0 : 1);
}

TEST(CliValidateJson, EveryNumberRecomputedFromTheReportImages) {
    TempDir dir;
    const std::string scene = write_scene(dir);
    const ValidateRun def = validate(dir, scene, "report", "");
    ASSERT_FALSE(def.j.is_null());
    ASSERT_EQ(def.m.pixels, 48u);
    // The quad covers the middle of the frame, not its corners.
    EXPECT_GT(def.m.covered, 8u);
    EXPECT_LT(def.m.covered, 48u);
    expect_json_matches(def, 1e-3);
    EXPECT_TRUE(def.j["pass"].get<bool>());
    EXPECT_EQ(def.status, 0);
}

TEST(CliValidateJson, ATighterTolFailsExactlyThePixelsAboveIt) {
    TempDir dir;
    const std::string scene = write_scene(dir);
    const ValidateRun def = validate(dir, scene, "report", "");
    ASSERT_EQ(def.m.pixels, 48u);
    // A tolerance between two pixels' rels, clear of rounding on both sides, as near the median
    // as possible: some pixels then fail and some pass, and the JSON must say which count.
    std::vector<double> rels;
    for (double r : def.m.pixel_rel)
        if (r >= 0) rels.push_back(r);
    std::sort(rels.begin(), rels.end());
    double tol = 0, best_distance = 0;
    for (size_t i = 0; i + 1 < rels.size(); ++i) {
        const double a = rels[i], b = rels[i + 1];
        if (b - a <= 2 * (rounding_bound(a) + rounding_bound(b))) continue;  // twice what is needed
        const double distance = std::abs(double(i + 1) - double(rels.size()) / 2.0);
        if (tol == 0 || distance < best_distance) {
            best_distance = distance;
            tol = 0.5 * (a + b);
        }
    }
    std::string listed;
    for (double r : rels) listed += " " + std::to_string(r);
    ASSERT_GT(tol, 0.0) << "no tolerance separates the pixels' rels clear of rounding:" << listed;
    char arg[64];
    std::snprintf(arg, sizeof arg, " --rel-tol %.17g", tol);
    const double tol_parsed = std::strtod(arg + 11, nullptr);
    const ValidateRun tight = validate(dir, scene, "tight", arg);
    ASSERT_EQ(tight.m.pixels, 48u);
    expect_json_matches(tight, tol_parsed);
    const size_t failing = tight.j["failing_pixels"].get<size_t>();
    EXPECT_GT(failing, 0u);
    EXPECT_LT(failing, tight.m.covered);
    EXPECT_FALSE(tight.j["pass"].get<bool>());
    EXPECT_EQ(tight.status, 1);
}

}  // namespace
}  // namespace clshade
