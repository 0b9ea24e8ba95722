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
    return dir.write(
        "s.json",
        R"({"camera": {"position": [0, 0.5, 3], "look_at": [0, 0, 0], "width": 40, "height": 30},
      "meshes": [{"obj": "s.obj"}], "lights": [{"type": "environment", "image": "sky.exr")" +
            env_keys + "}]}");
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
    const std::string render =
        std::string(CLSHADE_BINARY) + " render " + s + " -o " + dir.file("o.png");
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
    expect_input_error(std::string(CLSHADE_BINARY) + " validate " + zero,
                       {"lights[0].resolution[0]"});
}

TEST(CliEnvironment, ValidateOnAFastMethodChecksExactAndReportsTheFastError) {
    TempDir dir;
    et::write_image(dir.file("sky.exr"), 32, 16, et::varied(32, 16));
    const std::string s = scene(dir, R"(, "method": "median-cut", "median_cut_lights": 64)");
    const auto r = run_command(std::string(CLSHADE_BINARY) + " validate " + s + " --json");
    ASSERT_EQ(r.status, 0) << r.err << r.out;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_TRUE(j["pass"].get<bool>());
    // Pass/fail: the kernel against the reference evaluating the same median-cut lights (SPEC §6).
    EXPECT_LE(j["max_rel_err"].get<double>(), 1e-3);
    // The approximation against the exact model, both shaded by the reference.
    ASSERT_TRUE(j.contains("approximations") && j["approximations"].contains("environment"))
        << r.out;
    const nlohmann::json& a = j["approximations"]["environment"];
    EXPECT_EQ(a["method"], "median-cut");
    EXPECT_EQ(a["pixels"], j["covered"]);
    const double mean = a["mean_rel_err"].get<double>();
    const double p99 = a["p99_rel_err"].get<double>();
    EXPECT_GT(mean, 0.0);  // 64 lights are not 512 texels
    // Both numbers recomputed from the two images they compare: the reference's median-cut image
    // and its exact one, each the reference.exr of a `validate --report` (the exact one of the
    // same scene with "method": "exact"). Per covered pixel rel = the largest over R, G, B of
    // |a − e| / max(|e|, 1e-3·max_e) (SPEC §6's formula, e the exact image); p99 = the
    // ⌈0.99·n⌉-th smallest. reference.exr rounds the doubles to float (|q − x| ≤ u|x|, u = 2^-24),
    // which moves each rel, and so the mean and any order statistic, by less than 3u·(1 + rel).
    auto read_rgba = [](const std::string& path) {
        std::vector<float> px;
        auto in = OIIO::ImageInput::open(path);
        if (!in || in->spec().nchannels != 4) return px;
        px.resize(in->spec().image_pixels() * 4);
        if (!in->read_image(0, 0, 0, 4, OIIO::TypeDesc::FLOAT, px.data())) px.clear();
        return px;
    };
    std::string exact_json = testing::read_file(s);
    exact_json.replace(exact_json.find("\"median-cut\""), 12, "\"exact\"");
    const std::string exact_scene = dir.write("exact.json", exact_json);
    for (const auto& [scene_file, report] :
         {std::pair{s, "approx"}, std::pair{exact_scene, "exact"}})
        ASSERT_EQ(run_command(std::string(CLSHADE_BINARY) + " validate " + scene_file +
                              " --report " + dir.file(report))
                      .status,
                  0);
    const std::vector<float> approx = read_rgba(dir.file("approx/reference.exr"));
    const std::vector<float> exact = read_rgba(dir.file("exact/reference.exr"));
    ASSERT_EQ(approx.size(), 40u * 30 * 4);
    ASSERT_EQ(exact.size(), approx.size());
    double max_e = 0;
    for (size_t p = 0; p < 40 * 30; ++p)
        if (exact[p * 4 + 3] == 1.0f)
            for (int c = 0; c < 3; ++c) max_e = std::max(max_e, std::abs(double(exact[p * 4 + c])));
    std::vector<double> rels;
    for (size_t p = 0; p < 40 * 30; ++p) {
        if (exact[p * 4 + 3] != 1.0f) continue;
        double rel = 0;
        for (int c = 0; c < 3; ++c) {
            const double ev = exact[p * 4 + c], av = approx[p * 4 + c];
            rel = std::max(rel, std::abs(av - ev) / std::max(std::abs(ev), 1e-3 * max_e));
        }
        rels.push_back(rel);
    }
    ASSERT_EQ(rels.size(), j["covered"].get<size_t>());
    double sum = 0;
    for (double x : rels) sum += x;
    std::sort(rels.begin(), rels.end());
    const double want_mean = sum / rels.size();
    const double want_p99 = rels[static_cast<size_t>(std::ceil(0.99 * rels.size())) - 1];
    const double u = 0x1p-24;
    EXPECT_NEAR(mean, want_mean, 3 * u * (1 + rels.back()));
    EXPECT_NEAR(p99, want_p99, 3 * u * (1 + rels.back()));
    EXPECT_EQ(a["by_material"]["Ns<10"]["pixels"], j["covered"]);  // Ns 8 everywhere
    EXPECT_LT(a["by_material"]["diffuse_dominated"]["mean_rel_err"].get<double>(), 0.05);
}

}  // namespace
}  // namespace clshade
