// The SPEC §6 judge itself (host/validate/metrics.h) on tiny hand-made images: every number
// compare_images and metrics_json report is checked against a value computed by hand in the
// comments beside it. Kernel values are floats, so the inputs are chosen exactly representable
// (sums of powers of two) and the expected numbers follow from exact arithmetic.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include "host/validate/metrics.h"

namespace clshade {
namespace {

struct Px {
    double r[3];  // reference
    float k[3];   // kernel
    bool ref_covered = true;
    bool kernel_covered = true;
};

struct Pair {
    ShadedImage k;
    reference::Image r;
};

// A width × height pair of images from pixels in scan order (row 0 first).
Pair make(int width, int height, const std::vector<Px>& px) {
    Pair p;
    p.k.width = p.r.width = width;
    p.k.height = p.r.height = height;
    EXPECT_EQ(px.size(), static_cast<size_t>(width) * height);
    for (const Px& q : px) {
        for (int c = 0; c < 3; ++c) {
            p.k.rgb.push_back(q.k[c]);
            p.r.rgb.push_back(q.r[c]);
        }
        p.k.covered.push_back(q.kernel_covered ? 1 : 0);
        p.r.covered.push_back(q.ref_covered ? 1 : 0);
    }
    return p;
}

constexpr double kInf = std::numeric_limits<double>::infinity();
const float kNaN = std::numeric_limits<float>::quiet_NaN();

// 3×2, five covered pixels, errors at known places:
//   (0,0) r (1,2,4)  k (1,2,4)        rel 0, 0, 0                      abs 0
//   (1,0) r (8,8,8)  k (8.5,8,8)      rel 0.5/8 = 0.0625 (R)           abs 0.5
//   (2,0) r (2,2,2)  k (2,2,1.75)     rel 0.25/2 = 0.125 (B)           abs 0.25
//   (0,1) r (4,4,4)  k (4,4,4.25)     rel 0.25/4 = 0.0625 (B)          abs 0.25
//   (1,1) r (0,0,0)  k (0,0,2^-8)     rel 2^-8 / (1e-3·8) = 0.48828125 (B, from the floor)
//   (2,1) uncovered on both sides: k 100 against r 0.5 must not count (and 0.5 < 8 leaves max_r).
// max_r = 8 (the largest reference value over the covered pixels).
Pair known_errors() {
    const float tiny = 1.0f / 256.0f;  // 2^-8, exact
    return make(3, 2,
                {{{1, 2, 4}, {1, 2, 4}},
                 {{8, 8, 8}, {8.5f, 8, 8}},
                 {{2, 2, 2}, {2, 2, 1.75f}},
                 {{4, 4, 4}, {4, 4, 4.25f}},
                 {{0, 0, 0}, {0, 0, tiny}},
                 {{0.5, 0.5, 0.5}, {100, 100, 100}, false, false}});
}

TEST(ValidateMetrics, KnownErrorsAtKnownPixels) {
    const Pair p = known_errors();
    const ValidationMetrics m = compare_images(p.k, p.r, 0.1);
    EXPECT_EQ(m.pixels, 6u);
    EXPECT_EQ(m.covered, 5u);
    EXPECT_DOUBLE_EQ(m.max_r, 8.0);
    // (1,1)'s blue: |2^-8 − 0| / max(0, 0.008) = 0.00390625 / 0.008 = 0.48828125.
    EXPECT_DOUBLE_EQ(m.max_rel_err, 0.48828125);
    EXPECT_EQ(m.worst_x, 1);
    EXPECT_EQ(m.worst_y, 1);
    // mean over 5 pixels × 3 channels: (0.0625 + 0.125 + 0.0625 + 0.48828125) / 15 = 0.04921875.
    EXPECT_DOUBLE_EQ(m.mean_rel_err, 0.73828125 / 15.0);
    EXPECT_DOUBLE_EQ(m.mean_rel_err, 0.04921875);
    EXPECT_DOUBLE_EQ(m.max_abs_err, 0.5);
    // Σ abs² = 0.25 + 0.0625 + 0.0625 + 2^-16 = 0.3750152587890625 over 15 values.
    const double rmse = std::sqrt(0.3750152587890625 / 15.0);
    EXPECT_NEAR(rmse, 0.158117, 1e-6);  // the hand value, written out
    EXPECT_DOUBLE_EQ(m.rmse, rmse);
    // psnr = 20·log10(max_r / rmse) = 20·log10(8 / 0.158117...) ≈ 34.08 dB.
    EXPECT_DOUBLE_EQ(m.psnr_db, 20.0 * std::log10(8.0 / rmse));
    EXPECT_NEAR(m.psnr_db, 34.082, 1e-3);
    // tol 0.1: (2,0) at 0.125 and (1,1) at 0.488 fail; (1,0) and (0,1) at 0.0625 pass.
    EXPECT_EQ(m.failing_pixels, 2u);
    EXPECT_FALSE(m.pass);
    EXPECT_DOUBLE_EQ(m.rel_tol, 0.1);

    // The same images at tol 1e-3: all four pixels with any error fail; at tol 0.5 all pass.
    const ValidationMetrics strict = compare_images(p.k, p.r, 1e-3);
    EXPECT_EQ(strict.failing_pixels, 4u);
    EXPECT_FALSE(strict.pass);
    const ValidationMetrics loose = compare_images(p.k, p.r, 0.5);
    EXPECT_EQ(loose.failing_pixels, 0u);
    EXPECT_TRUE(loose.pass);
}

TEST(ValidateMetrics, RelativeErrorMapIsThePerPixelLargestRel) {
    const Pair p = known_errors();
    const std::vector<double> map = relative_error_map(p.k, p.r);
    ASSERT_EQ(map.size(), 6u);
    const double want[6] = {0.0, 0.0625, 0.125, 0.0625, 0.48828125, 0.0};  // 0 where uncovered
    for (int i = 0; i < 6; ++i) EXPECT_DOUBLE_EQ(map[i], want[i]) << "pixel " << i;
}

TEST(ValidateMetrics, JsonCarriesEveryNumber) {
    const Pair p = known_errors();
    const nlohmann::json j = metrics_json(compare_images(p.k, p.r, 0.1));
    for (const char* key : {"pixels", "covered", "max_rel_err", "mean_rel_err", "max_abs_err",
                            "rmse", "psnr_db", "failing_pixels", "worst_pixel", "pass"})
        ASSERT_TRUE(j.contains(key)) << key;
    EXPECT_EQ(j["pixels"].get<int>(), 6);
    EXPECT_EQ(j["covered"].get<int>(), 5);
    EXPECT_DOUBLE_EQ(j["max_rel_err"].get<double>(), 0.48828125);
    EXPECT_DOUBLE_EQ(j["mean_rel_err"].get<double>(), 0.04921875);
    EXPECT_DOUBLE_EQ(j["max_abs_err"].get<double>(), 0.5);
    const double rmse = std::sqrt(0.3750152587890625 / 15.0);
    EXPECT_DOUBLE_EQ(j["rmse"].get<double>(), rmse);
    EXPECT_DOUBLE_EQ(j["psnr_db"].get<double>(), 20.0 * std::log10(8.0 / rmse));
    EXPECT_EQ(j["failing_pixels"].get<int>(), 2);
    EXPECT_EQ(j["worst_pixel"], nlohmann::json::array({1, 1}));
    EXPECT_EQ(j["pass"], false);
    // The JSON text round-trips the doubles exactly (what `validate --json` prints).
    const nlohmann::json back = nlohmann::json::parse(j.dump(2));
    EXPECT_EQ(back["rmse"].get<double>(), rmse);
}

// SPEC §6's floor: a pixel whose reference is tiny takes its rel from 1e-3·max_r, not from |r|.
//   max_r = 4 -> floor 0.004.
//   (0,0) r (4,4,4)        k (4,4,4)                     rel 0
//   (1,0) r 2^-20 (all)    k 2^-20 + 2^-9 in G           rel 2^-9 / 0.004 = 0.48828125
//                                                        (not 2^-9 / 2^-20 = 2048)
//   (2,0) r 0.5 (> floor)  k 0.5 + 2^-9 in B             rel 2^-9 / 0.5 = 0.00390625 (|r| wins)
TEST(ValidateMetrics, TinyReferenceTakesItsRelFromTheFloor) {
    const double r_tiny = std::ldexp(1.0, -20);
    const float k_tiny = static_cast<float>(r_tiny + std::ldexp(1.0, -9));  // exact in float
    ASSERT_EQ(static_cast<double>(k_tiny) - r_tiny, std::ldexp(1.0, -9));
    const Pair p = make(3, 1,
                        {{{4, 4, 4}, {4, 4, 4}},
                         {{r_tiny, r_tiny, r_tiny},
                          {static_cast<float>(r_tiny), k_tiny, static_cast<float>(r_tiny)}},
                         {{0.5, 0.5, 0.5}, {0.5f, 0.5f, 0.5f + 1.0f / 512.0f}}});
    const ValidationMetrics m = compare_images(p.k, p.r, 0.01);
    EXPECT_DOUBLE_EQ(m.max_r, 4.0);
    EXPECT_DOUBLE_EQ(m.max_rel_err, std::ldexp(1.0, -9) / 0.004);
    EXPECT_DOUBLE_EQ(m.max_rel_err, 0.48828125);
    EXPECT_EQ(m.worst_x, 1);
    EXPECT_EQ(m.worst_y, 0);
    EXPECT_EQ(m.failing_pixels, 1u);  // (2,0) at 0.0039 passes tol 0.01
    const std::vector<double> map = relative_error_map(p.k, p.r);
    EXPECT_DOUBLE_EQ(map[1], 0.48828125);
    EXPECT_DOUBLE_EQ(map[2], 0.00390625);
}

// SPEC §6: kernel coverage must match too; a pixel only one side covers fails, and counts once.
//   (0,0) both covered, equal                              -> passes
//   (1,0) reference covers (1,1,1), kernel does not (0)     -> fails (one pixel, not two)
//   (2,0) kernel covers, reference does not                 -> fails
//   (3,0) neither covers                                    -> not compared
//   (4,0) reference covers (0.25), kernel does not but holds the same values: rel 0, still fails
TEST(ValidateMetrics, PixelsOnlyOneSideCoversFailOnce) {
    const Pair p = make(5, 1,
                        {{{1, 1, 1}, {1, 1, 1}},
                         {{1, 1, 1}, {0, 0, 0}, true, false},
                         {{0, 0, 0}, {0.5f, 0.5f, 0.5f}, false, true},
                         {{0, 0, 0}, {0, 0, 0}, false, false},
                         {{0.25, 0.25, 0.25}, {0.25f, 0.25f, 0.25f}, true, false}});
    const ValidationMetrics m = compare_images(p.k, p.r, 1e-3);
    EXPECT_EQ(m.pixels, 5u);
    EXPECT_EQ(m.covered, 3u);         // the reference's coverage: (0,0), (1,0), (4,0)
    EXPECT_EQ(m.failing_pixels, 3u);  // (1,0), (2,0), (4,0), each once
    EXPECT_FALSE(m.pass);
    EXPECT_DOUBLE_EQ(m.max_rel_err, 1.0);  // (1,0): |0 − 1| / 1
    EXPECT_EQ(m.worst_x, 1);

    // Coverage alone: the only difference is (4,0)'s coverage flag, and that fails validation.
    const Pair q = make(
        2, 1, {{{1, 1, 1}, {1, 1, 1}}, {{0.25, 0.25, 0.25}, {0.25f, 0.25f, 0.25f}, true, false}});
    const ValidationMetrics mq = compare_images(q.k, q.r, 1e-3);
    EXPECT_DOUBLE_EQ(mq.max_rel_err, 0.0);
    EXPECT_EQ(mq.failing_pixels, 1u);
    EXPECT_FALSE(mq.pass);
    EXPECT_EQ(metrics_json(mq)["pass"], false);
}

TEST(ValidateMetrics, IdenticalImagesPassWithInfinitePsnrAsNull) {
    const Pair p = make(2, 2,
                        {{{0.5, 0.25, 2}, {0.5f, 0.25f, 2}},
                         {{3, 0, 1}, {3, 0, 1}},
                         {{9, 9, 9}, {7, 7, 7}, false, false},  // uncovered: ignored
                         {{0.125, 1, 1}, {0.125f, 1, 1}}});
    const ValidationMetrics m = compare_images(p.k, p.r, 1e-3);
    EXPECT_EQ(m.covered, 3u);
    EXPECT_EQ(m.max_rel_err, 0.0);
    EXPECT_EQ(m.mean_rel_err, 0.0);
    EXPECT_EQ(m.max_abs_err, 0.0);
    EXPECT_EQ(m.rmse, 0.0);
    EXPECT_EQ(m.psnr_db, kInf);
    EXPECT_EQ(m.failing_pixels, 0u);
    EXPECT_TRUE(m.pass);
    ASSERT_GE(m.worst_x, 0);  // some covered pixel (all tie at 0)
    EXPECT_TRUE(p.r.covered[size_t(m.worst_y) * 2 + size_t(m.worst_x)]);
    const nlohmann::json j = metrics_json(m);
    EXPECT_TRUE(j["psnr_db"].is_null()) << j.dump();
    EXPECT_EQ(j["pass"], true);
    EXPECT_EQ(j["max_rel_err"].get<double>(), 0.0);
    EXPECT_EQ(j["rmse"].get<double>(), 0.0);
}

// A NaN the kernel wrote is infinitely wrong, whichever channel, whatever comes after it.
TEST(ValidateMetrics, NanInTheKernelImageFails) {
    const Pair p = make(3, 1,
                        {{{1, 1, 1}, {1, kNaN, 1}},
                         {{1, 1, 1}, {1.5f, 1, 1}},  // a finite error later in scan order
                         {{1, 1, 1}, {1, 1, 1}}});
    const ValidationMetrics m = compare_images(p.k, p.r, 1e-3);
    EXPECT_FALSE(m.pass);
    EXPECT_EQ(m.failing_pixels, 2u);
    EXPECT_EQ(m.max_rel_err, kInf);
    EXPECT_EQ(m.worst_x, 0);
    EXPECT_EQ(m.worst_y, 0);
    EXPECT_EQ(m.max_abs_err, kInf);
    EXPECT_FALSE(std::isfinite(m.mean_rel_err));
    EXPECT_FALSE(std::isfinite(m.rmse));
    EXPECT_EQ(relative_error_map(p.k, p.r)[0], kInf);
    EXPECT_DOUBLE_EQ(relative_error_map(p.k, p.r)[1], 0.5);
    const nlohmann::json j = metrics_json(m);
    EXPECT_TRUE(j["max_rel_err"].is_null()) << j.dump();
    EXPECT_TRUE(j["mean_rel_err"].is_null());
    EXPECT_TRUE(j["max_abs_err"].is_null());
    EXPECT_TRUE(j["rmse"].is_null());
    EXPECT_TRUE(j["psnr_db"].is_null());
    EXPECT_EQ(j["worst_pixel"], nlohmann::json::array({0, 0}));
    EXPECT_EQ(j["pass"], false);
}

// A NaN in the reference cannot be agreed with: the pixel fails and every error that includes it
// is infinite (null in JSON), none of them silently skips it.
TEST(ValidateMetrics, NanInTheReferenceFails) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const Pair p = make(3, 1,
                        {{{1, 1, 1}, {1, 1, 1}},
                         {{1, 1, nan}, {1, 1, 1}},
                         {{2, 2, 2}, {2, 2, 2.25f}}});  // rel 0.125, abs 0.25 elsewhere
    const ValidationMetrics m = compare_images(p.k, p.r, 1e-3);
    EXPECT_FALSE(m.pass);
    EXPECT_EQ(m.failing_pixels, 2u);
    EXPECT_DOUBLE_EQ(m.max_r, 2.0);  // the NaN does not poison the floor
    EXPECT_EQ(m.max_rel_err, kInf);
    EXPECT_EQ(m.worst_x, 1);
    EXPECT_EQ(m.max_abs_err, kInf);  // not the 0.25 of the finite pixels
    EXPECT_FALSE(std::isfinite(m.rmse));
    EXPECT_EQ(relative_error_map(p.k, p.r)[1], kInf);
    const nlohmann::json j = metrics_json(m);
    EXPECT_TRUE(j["max_rel_err"].is_null()) << j.dump();
    EXPECT_TRUE(j["max_abs_err"].is_null()) << j.dump();
    EXPECT_TRUE(j["rmse"].is_null());
    EXPECT_TRUE(j["psnr_db"].is_null());
    EXPECT_EQ(j["worst_pixel"], nlohmann::json::array({1, 0}));
    EXPECT_EQ(j["pass"], false);
}

// "passes when the largest rel is ≤ --rel-tol": exactly at the tolerance passes, above fails.
//   (0,0) r 1, k 1 + 2^-10           rel 2^-10 exactly (0.0009765625)
//   (1,0) r 2, k 2 + 2^-9            rel 2^-10 exactly
TEST(ValidateMetrics, RelExactlyAtTolerancePassesAndJustAboveFails) {
    const double tol = std::ldexp(1.0, -10);
    const Pair at =
        make(2, 1, {{{1, 1, 1}, {1 + 1.0f / 1024, 1, 1}}, {{2, 2, 2}, {2, 2 + 1.0f / 512, 2}}});
    const ValidationMetrics m = compare_images(at.k, at.r, tol);
    EXPECT_EQ(m.max_rel_err, tol);
    EXPECT_EQ(m.failing_pixels, 0u);
    EXPECT_TRUE(m.pass);
    const ValidationMetrics below = compare_images(at.k, at.r, std::nextafter(tol, 0.0));
    EXPECT_EQ(below.failing_pixels, 2u);
    EXPECT_FALSE(below.pass);
    // One float ulp of 1 (2^-23) above the tolerance: rel 2^-10 + 2^-23 fails tol 2^-10.
    const Pair above = make(1, 1, {{{1, 1, 1}, {1, 1, 1 + 1.0f / 1024 + 0x1p-23f}}});
    const ValidationMetrics ma = compare_images(above.k, above.r, tol);
    EXPECT_EQ(ma.max_rel_err, tol + std::ldexp(1.0, -23));
    EXPECT_EQ(ma.failing_pixels, 1u);
    EXPECT_FALSE(ma.pass);
    EXPECT_EQ(metrics_json(ma)["pass"], false);
}

// A judge that passes everything would be caught: an error of e, at tolerances around e.
TEST(ValidateMetrics, ARelTolSmallerThanTheErrorFails) {
    for (int e = 1; e <= 20; e += 3) {
        const float k = 1.0f + std::ldexp(1.0f, -e);  // rel 2^-e against r = 1
        const Pair p = make(2, 1, {{{1, 1, 1}, {1, 1, 1}}, {{1, 1, 1}, {1, 1, k}}});
        const double rel = std::ldexp(1.0, -e);
        const ValidationMetrics fail = compare_images(p.k, p.r, rel / 2);
        EXPECT_FALSE(fail.pass) << "error 2^-" << e;
        EXPECT_EQ(fail.failing_pixels, 1u) << "error 2^-" << e;
        EXPECT_EQ(fail.max_rel_err, rel);
        EXPECT_EQ(fail.worst_x, 1);
        const ValidationMetrics pass = compare_images(p.k, p.r, rel * 2);
        EXPECT_TRUE(pass.pass) << "error 2^-" << e;
        EXPECT_EQ(pass.failing_pixels, 0u);
    }
    // The default tolerance (SPEC: 1e-3) against a 1% error.
    const Pair p = make(1, 1, {{{1, 1, 1}, {1.01f, 1, 1}}});
    EXPECT_FALSE(compare_images(p.k, p.r, 1e-3).pass);
}

TEST(ValidateMetrics, DifferentSizesAreRefused) {
    Pair p = make(2, 1, {{{1, 1, 1}, {1, 1, 1}}, {{1, 1, 1}, {1, 1, 1}}});
    p.r.width = 1;
    p.r.height = 2;
    EXPECT_THROW(compare_images(p.k, p.r, 1e-3), std::logic_error);
    EXPECT_THROW(relative_error_map(p.k, p.r), std::logic_error);
}

}  // namespace
}  // namespace clshade
