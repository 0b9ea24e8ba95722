// Tests written because a loader mutant survived the rest of the suite (scripts/mutate.py
// --rebuild, scripts/mutants/host.txt, docs/testing.md): each names the mutants it kills.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>

#include "loaders/environment.h"
#include "loaders/lights/median_cut.h"
#include "loaders/obj_loader.h"
#include "loaders_test_util.h"

namespace clshade {
namespace {

using ::testing::HasSubstr;
using testing_loaders::input_error_of;
using testing_loaders::ScratchDir;

const char kTriangle[] = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n";

// An OBJ using the given MTL library, loaded into a fresh scene.
Scene load_with_mtl(const ScratchDir& dir, const std::string& mtl) {
    dir.write("lib.mtl", mtl);
    Scene s;
    load_obj_into(s, dir.write("m.obj", std::string("mtllib lib.mtl\nusemtl a\n") + kTriangle),
                  glm::dmat4(1.0));
    return s;
}

// Ns is an exponent ≥ 0 (SPEC §3.2's S = max(0, ·)^Ns; 0 is allowed, see kernel_mutation_kill_
// test's ZeroBaseGivesZeroEvenForNsZero): a negative one is bad input naming the MTL line.
// Kills: mtl-ns-negative-accepted.
TEST(MtlNs, NegativeExponentIsBadInputAndZeroIsNot) {
    ScratchDir dir;
    const std::string msg =
        input_error_of([&] { load_with_mtl(dir, "newmtl a\nKd 0.5\nNs -3\n"); });
    EXPECT_THAT(msg, HasSubstr("lib.mtl"));
    EXPECT_THAT(msg, HasSubstr("line 3"));
    EXPECT_THAT(msg, HasSubstr("negative"));
    const Scene s = load_with_mtl(dir, "newmtl a\nNs 0\n");
    ASSERT_EQ(s.materials.size(), 2u);
    EXPECT_EQ(s.materials[1].Ns, 0.0f);
}

// SPEC §3.2: illum 0, 1 and 2 are the models; any other shades as 2 "with one warning per
// material". loaders_obj_test checks 5 and 7; the boundary is 3.
// Kills: mtl-illum-warning.
TEST(MtlIllum, ThreeIsTheFirstUnsupportedModelAndWarns) {
    ScratchDir dir;
    const Scene s = load_with_mtl(
        dir, "newmtl a\nillum 3\nnewmtl b\nillum 2\nnewmtl c\nillum 1\nnewmtl d\nillum 0\n");
    ASSERT_EQ(s.materials.size(), 5u);
    EXPECT_EQ(s.materials[1].illum, 3);
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_THAT(s.warnings[0], HasSubstr("'a'"));
    EXPECT_THAT(s.warnings[0], HasSubstr("illum 3"));
}

// A uniform 5 × 4 map: the median cut's first split runs along the angularly longer side (the
// columns: 2π against π) at the first column boundary where the cumulative energy reaches half,
// which is after column 3 (3/5 of it; 2/5 is short). Each of the two lights then points along its
// region's irradiance vector, which by symmetry is the direction of the region's middle: column
// 1 (φ = −72°) for columns 0–2, between columns 3 and 4 (φ = 108°) for the rest; ω = (sinθ sinφ,
// cosθ, −sinθ cosφ), the rows' cosθ cancelling. A cut at any other fraction moves both.
// (The half falls inside a column on purpose: at an exact tie, rounding in the energy table
// decides the column; docs/testing.md.)
// Kills: median-cut-split-quarter.
TEST(MedianCutSplit, FirstCutIsWhereTheCumulativeEnergyReachesHalf) {
    EnvironmentMap map;
    map.width = 5;
    map.height = 4;
    map.rgb.assign(size_t(map.width) * map.height * 3, 1.0f);
    const std::vector<MedianCutLight> two = median_cut_lights(map, 0.0, 1.0, 2);
    ASSERT_EQ(two.size(), 2u);
    const double s72 = 0.95105651629515357, c72 = 0.30901699437494742;  // sin, cos 72°
    const glm::dvec3 first(-s72, 0, -c72), rest(s72, 0, c72);           // φ = −72°, φ = 108°
    const bool in_order = two[0].direction.x < 0;
    const glm::dvec3 a = in_order ? two[0].direction : two[1].direction;
    const glm::dvec3 b = in_order ? two[1].direction : two[0].direction;
    for (int c = 0; c < 3; ++c) {
        EXPECT_NEAR(a[c], first[c], 1e-9) << "columns 0-2, component " << c;
        EXPECT_NEAR(b[c], rest[c], 1e-9) << "columns 3-4, component " << c;
    }
}

}  // namespace
}  // namespace clshade
