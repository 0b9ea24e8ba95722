// Area lights through the built binary (SPEC §3.4, §6): every area example validates (the kernel
// against the reference evaluating the same method at the usual tolerance) and reports
// approximations.area against the reference's exact quadrature. Each example's bounds are what
// the method measured there (a guard against getting worse, not issue 12's goal of mean ≤ 2 %,
// p99 ≤ 10 %, which the LTC fit does not reach yet: docs/area_lights.md); bad area input exits 2
// with one line.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <string>

#include "tests/support/process.h"

namespace clshade {
namespace {

using ::testing::HasSubstr;
using testing::run_command;
using testing::TempDir;

const std::string kBin = CLSHADE_BINARY;
const std::string kExamples = std::string(CLSHADE_SOURCE_DIR) + "/examples/";

nlohmann::json validate(const std::string& scene, const std::string& size) {
    const auto r = run_command(kBin + " validate " + scene + " --json " + size);
    EXPECT_EQ(r.status, 0) << scene << "\n" << r.err << r.out;
    if (r.status != 0) return nlohmann::json::object();
    return nlohmann::json::parse(r.out);
}

struct Example {
    const char* file;
    const char* method;
    double mean_goal, p99_goal;
};

class AreaExamples : public ::testing::TestWithParam<Example> {};

TEST_P(AreaExamples, ValidatesAndReportsTheMethodsErrorAgainstTheExactIntegral) {
    const Example& e = GetParam();
    const nlohmann::json j = validate(kExamples + e.file, "--width 192 --height 54");
    ASSERT_TRUE(j.contains("pass")) << j.dump();
    EXPECT_TRUE(j["pass"].get<bool>()) << j.dump();
    EXPECT_LE(j["max_rel_err"].get<double>(), 1e-3);
    ASSERT_TRUE(j.contains("approximations") && j["approximations"].contains("area")) << j.dump();
    const nlohmann::json& a = j["approximations"]["area"];
    EXPECT_EQ(a["method"], e.method);
    EXPECT_EQ(a["pixels"], j["covered"]);
    EXPECT_GT(a["mean_rel_err"].get<double>(), 0.0);  // an approximation: not the exact image
    EXPECT_LE(a["mean_rel_err"].get<double>(), e.mean_goal) << a.dump();
    EXPECT_LE(a["p99_rel_err"].get<double>(), e.p99_goal) << a.dump();
}

INSTANTIATE_TEST_SUITE_P(Examples, AreaExamples,
                         // area_room: issue 12's goals themselves (mean ≤ 2 %, p99 ≤ 10 %);
                         // the other two: where stop 28's table (N's own cosine in the wide
                         // lobes) leaves them, not yet the goals — measured here 0.050 / 0.53
                         // and 0.052 / 0.60 (docs/area_lights.md, "Measured on the example").
                         ::testing::Values(Example{"area_spheres.json", "ltc", 0.055, 0.6},
                                           Example{"area_polygon_two_sided.json", "ltc", 0.06,
                                                   0.65},
                                           Example{"area_room.json", "ltc", 0.02, 0.10}),
                         [](const ::testing::TestParamInfo<Example>& param_info) {
                             std::string name = param_info.param.file;
                             name = name.substr(0, name.find('.'));
                             return name;
                         });

TEST(CliArea, BadAreaInputExitsTwoWithOneLine) {
    TempDir dir;
    dir.write("t.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    const std::string s = dir.write("s.json", R"({"meshes": [{"obj": "t.obj"}], "lights": [
        {"type": "area", "shape": "polygon", "vertices": [[0, 2, 0], [1, 2, 0], [1, 2.5, 1], [0, 2, 1]],
         "radiance": 1}]})");
    const auto r = run_command(kBin + " render " + s + " -o " + dir.file("o.png"));
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_THAT(r.err, HasSubstr("s.json: lights[0].vertices["));
    EXPECT_THAT(r.err, HasSubstr("off the polygon's plane"));
    EXPECT_FALSE(testing::file_exists(dir.file("o.png")));
}

}  // namespace
}  // namespace clshade
