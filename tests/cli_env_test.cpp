// clshade — environment lights through the built binary: bad input exits 2 with one line naming
// the file and the place (SPEC §5), and validate reports a fast method's error beside pass/fail.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "env_test_util.h"
#include "tests/support/process.h"

namespace clshade {
namespace {

namespace et = env_testing;
using ::testing::HasSubstr;
using testing::run_command;
using testing::TempDir;

std::string scene(const TempDir& dir, const std::string& env_keys) {
    dir.write("s.obj", et::sphere_obj(8, 16, 1.0));
    dir.write("s.mtl", "newmtl m\nKd 0.6 0.5 0.4\nKs 0.02 0.02 0.02\nNs 8\n");
    return dir.write("s.json", R"({"camera": {"position": [0, 0.5, 3], "look_at": [0, 0, 0], "width": 40, "height": 30},
      "meshes": [{"obj": "s.obj"}], "lights": [{"type": "environment", "image": "sky.exr")" + env_keys + "}]}");
}

void expect_input_error(const std::string& cmd, const std::vector<std::string>& parts) {
    const auto r = run_command(cmd);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    for (const std::string& p : parts) EXPECT_THAT(r.err, HasSubstr(p));
}

TEST(CliEnvironment, BadEnvironmentInputExitsTwoNamingFileAndPlace) {
    TempDir dir;
    const std::string s = scene(dir, R"(, "resolution": [64, 8])");
    const std::string render = std::string(CLSHADE_BINARY) + " render " + s + " -o " + dir.file("o.png");
    expect_input_error(render, {"s.json: lights[0].image", "file not found", dir.file("sky.exr")});
    dir.write("sky.exr", "garbage");
    expect_input_error(render, {"s.json: lights[0].image: cannot read the environment image"});
    std::vector<float> rgb = et::uniform(16, 8, 1.0f);
    rgb[(4 * 16 + 9) * 3] = std::nanf("");
    et::write_image(dir.file("sky.exr"), 16, 8, rgb);
    expect_input_error(render, {"lights[0].image", "texel (9, 4)"});
    et::write_image(dir.file("sky.exr"), 16, 8, et::uniform(16, 8, 1.0f));
    expect_input_error(render, {"s.json: lights[0].resolution", "larger than the image"});
    const std::string zero = scene(dir, R"(, "resolution": [0, 8])");
    expect_input_error(std::string(CLSHADE_BINARY) + " validate " + zero, {"lights[0].resolution[0]"});
}

TEST(CliEnvironment, ValidateOnAFastMethodChecksExactAndReportsTheFastError) {
    TempDir dir;
    et::write_image(dir.file("sky.exr"), 32, 16, et::varied(32, 16));
    const std::string s = scene(dir, R"(, "method": "median-cut", "median_cut_lights": 64)");
    const auto r = run_command(std::string(CLSHADE_BINARY) + " validate " + s + " --json");
    ASSERT_EQ(r.status, 0) << r.err << r.out;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_TRUE(j["pass"].get<bool>());
    EXPECT_LE(j["max_rel_err"].get<double>(), 1e-3);  // the exact path against the reference
    const nlohmann::json& f = j["fast_environment"];
    EXPECT_EQ(f["method"], "median-cut");
    const double mean = f["errors"]["all"]["mean_rel_err"].get<double>();
    const double p99 = f["errors"]["all"]["p99_rel_err"].get<double>();
    EXPECT_GT(mean, 0.0);  // 64 lights are not 512 texels
    EXPECT_GE(p99, mean * 0.5);
    EXPECT_EQ(f["errors"]["Ns<10"]["pixels"], j["covered"]);
    EXPECT_LT(f["errors"]["diffuse_dominated"]["mean_rel_err"].get<double>(), 0.05);
}

}  // namespace
}  // namespace clshade
