// `clshade batch` end to end (issue 5): the built binary on small manifests of tests/data/batch.
#include <sys/stat.h>

#include <algorithm>
#include <set>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/support/process.h"

namespace clshade {
namespace {

using nlohmann::json;
using testing::file_exists;
using testing::read_file;
using testing::run_command;
using testing::TempDir;

const std::string kBin = CLSHADE_BINARY;
const std::string kData = std::string(CLSHADE_TEST_DATA) + "/batch";

std::string q(const std::string& s) { return "'" + s + "'"; }
testing::ProcessResult clshade(const std::string& args) { return run_command(kBin + " " + args); }
json report(const std::string& dir, const std::string& name = "batch-report.json") {
    return json::parse(read_file(dir + "/" + name));
}

// ball.json with its camera at `position` looking at `look_at`, written into `dir`.
std::string ball_scene_at(const TempDir& dir, const std::string& name, const std::string& position,
                          const std::string& look_at) {
    return dir.write(name, R"({"camera": {"position": )" + position + R"(, "look_at": )" + look_at +
                               R"(, "fov_y_deg": 40, "width": 64, "height": 48},
  "meshes": [{"obj": ")" + kData +
                               R"(/models/ball.obj"}],
  "ambient": 0.05, "background": [0.1, 0.1, 0.15],
  "lights": [{"type": "point", "position": [2, 3, 2], "intensity": 20},
             {"type": "directional", "direction": [-1, -1, -0.5], "radiance": 0.3}]})");
}

TEST(BatchCli, AFailingJobDoesNotStopTheOthersAndExitsOne) {
    TempDir out;
    // tests/data/batch/manifest.json: ball.json, missing_mesh.json (names an OBJ that is not
    // there), ball_phong.json — scene paths relative to the manifest's folder.
    const auto r = clshade("batch " + q(kData + "/manifest.json") + " -o " + q(out.path()));
    EXPECT_EQ(r.status, 1) << r.err;
    EXPECT_TRUE(file_exists(out.file("ball.png")));
    EXPECT_TRUE(file_exists(out.file("sub/phong.exr")));
    EXPECT_FALSE(file_exists(out.file("missing.png")));
    EXPECT_NE(r.err.find("missing.png"), std::string::npos) << r.err;
    EXPECT_NE(r.out.find("[3/3]"), std::string::npos) << "plain progress lines off a terminal:\n"
                                                      << r.out;
    const json j = report(out.path());
    ASSERT_EQ(j["outputs"].size(), 3u);
    EXPECT_EQ(j["outputs"][0]["status"], "ok");
    EXPECT_EQ(j["outputs"][1]["status"], "failed");
    EXPECT_NE(j["outputs"][1]["error"].get<std::string>().find("no_such_mesh.obj"),
              std::string::npos);
    EXPECT_EQ(j["outputs"][1]["scene"], "missing_mesh.json");
    EXPECT_EQ(j["outputs"][2]["status"], "ok");
    EXPECT_EQ(j["jobs"][1]["status"], "failed");
    EXPECT_EQ(j["summary"]["ok"], 2);
    EXPECT_EQ(j["summary"]["failed"], 1);
}

TEST(BatchCli, ValidateMeansWhatValidateMeans) {
    // Round 1's batch compared a median-cut image with the exact reference at a hard-coded 1e-3
    // and failed where `clshade validate` passed. Now both run the same pipeline: the kernel
    // against the reference's own median cut, the approximation's error reported beside it.
    TempDir out;
    const std::string scene =
        std::string(CLSHADE_SOURCE_DIR) + "/examples/env_sunset_median_cut.json";
    const std::string m =
        out.write("m.json", R"({"jobs": [{"scene": ")" + scene +
                                R"(", "output": "mc.png", "width": 96, "height": 54}]})");
    const auto b = clshade("batch " + q(m) + " -o " + q(out.file("o")) + " --validate --quiet");
    ASSERT_EQ(b.status, 0) << b.err;
    const json e = report(out.file("o"))["outputs"][0]["validation"];
    const auto v = clshade("validate " + q(scene) + " --width 96 --height 54 --json");
    ASSERT_EQ(v.status, 0) << v.err;
    const json j = json::parse(v.out);
    for (const char* key : {"pass", "max_rel_err", "mean_rel_err", "failing_pixels", "worst_pixel",
                            "covered", "rel_tol"})
        EXPECT_EQ(e[key], j[key]) << key;
    EXPECT_EQ(e["approximations"]["environment"]["method"], "median-cut");
    EXPECT_EQ(e["approximations"]["environment"]["mean_rel_err"],
              j["approximations"]["environment"]["mean_rel_err"]);
    // --rel-tol reaches the verdict: a tolerance below the kernel's rounding fails the output.
    TempDir strict;
    const auto s = clshade("batch " + q(m) + " -o " + q(strict.path()) +
                           " --validate --quiet --rel-tol 1e-12");
    EXPECT_EQ(s.status, 1) << s.err;
    const json r = report(strict.path());
    EXPECT_EQ(r["rel_tol"], 1e-12);
    EXPECT_EQ(r["outputs"][0]["validation"]["pass"], false);
    EXPECT_EQ(r["summary"]["validation_failed"], 1);
    EXPECT_EQ(
        clshade("batch " + q(m) + " -o " + q(strict.path()) + " --validate --rel-tol -1").status,
        2);
}

TEST(BatchCli, OutputIsBitIdenticalToRenderAndValidates) {
    TempDir out, single;
    const std::string m = out.write("m.json", R"({"jobs": [
        {"scene": ")" + kData + R"(/ball.json", "output": "ball.png", "exposure": 0.5},
        {"scene": ")" + kData + R"(/ball_phong.json", "output": "phong.exr"}]})");
    const auto r = clshade("batch " + q(m) + " -o " + q(out.file("o")) + " --validate --quiet");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(r.out, "") << "--quiet prints nothing";
    ASSERT_EQ(clshade("render " + q(kData + "/ball.json") + " --exposure 0.5 -o " +
                      q(single.file("ball.png")))
                  .status,
              0);
    ASSERT_EQ(
        clshade("render " + q(kData + "/ball_phong.json") + " -o " + q(single.file("phong.exr")))
            .status,
        0);
    const std::string a = read_file(out.file("o/ball.png")), b = read_file(single.file("ball.png"));
    ASSERT_FALSE(a.empty());
    EXPECT_TRUE(a == b) << "batch PNG differs from clshade render's";
    EXPECT_TRUE(read_file(out.file("o/phong.exr")) == read_file(single.file("phong.exr")))
        << "batch EXR differs from clshade render's";
    const json j = report(out.file("o"));
    for (const json& e : j["outputs"]) {
        ASSERT_TRUE(e.contains("validation")) << e.dump();
        EXPECT_EQ(e["validation"]["pass"], true) << e.dump();
        EXPECT_LE(e["validation"]["max_rel_err"].get<double>(), 1e-3);
        EXPECT_GT(e["validation"]["covered"].get<double>(), 0);
    }
}

TEST(BatchCli, TwoSceneFilesSharingAnObjReadItOnceAndMatchRender) {
    TempDir out, single;
    // ball.json and ball_phong.json are different files that both name models/ball.obj (the
    // second rotated 30 degrees); the OBJ and its MTL are read once for the batch.
    const std::string m = out.write("m.json", R"({"jobs": [
        {"scene": ")" + kData + R"(/ball.json", "output": "ball.exr"},
        {"scene": ")" + kData + R"(/ball_phong.json", "output": "phong.png"}]})");
    const auto r = clshade("batch " + q(m) + " -o " + q(out.file("o")));
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("2 files read, 1 reused"), std::string::npos) << r.out;
    const json j = report(out.file("o"));
    EXPECT_EQ(j["summary"]["scene_loads"], 2);
    EXPECT_EQ(j["summary"]["assets_loaded"], 2) << "ball.obj and ball.mtl";
    EXPECT_EQ(j["summary"]["assets_reused"], 1) << "ball.obj, for the second scene";
    EXPECT_EQ(j["summary"]["assets"]["obj"], json({{"loaded", 1}, {"reused", 1}}));
    EXPECT_EQ(j["summary"]["assets"]["mtl"], json({{"loaded", 1}, {"reused", 0}}));
    ASSERT_EQ(
        clshade("render " + q(kData + "/ball.json") + " -o " + q(single.file("ball.exr"))).status,
        0);
    ASSERT_EQ(
        clshade("render " + q(kData + "/ball_phong.json") + " -o " + q(single.file("phong.png")))
            .status,
        0);
    const std::string a = read_file(out.file("o/ball.exr")), b = read_file(out.file("o/phong.png"));
    ASSERT_FALSE(a.empty());
    ASSERT_FALSE(b.empty());
    EXPECT_TRUE(a == read_file(single.file("ball.exr")))
        << "batch EXR differs from clshade render's";
    EXPECT_TRUE(b == read_file(single.file("phong.png")))
        << "batch PNG differs from clshade render's";
}

TEST(BatchCli, CameraPathFramesMoveAndHitTheKeys) {
    TempDir out;
    const std::string k0 = "[0, 1.5, 3.5]", k1 = "[3, 1.2, 1.5]", k2 = "[2.5, 2.5, -2.5]";
    const std::string at = "[0, 0.5, 0]";
    // The frames job, then three single jobs whose scene cameras are the keys.
    const std::string m = out.write("m.json", R"({"jobs": [
        {"scene": ")" + kData + R"(/ball.json", "output": "walk/walk_###.png",
         "frames": {"count": 5, "camera_path": [
           {"t": 0, "position": )" + k0 + R"(, "look_at": )" +
                                                  at + R"(},
           {"t": 1, "position": )" + k1 + R"(, "look_at": )" +
                                                  at + R"(},
           {"t": 2, "position": )" + k2 + R"(, "look_at": )" +
                                                  at + R"(}]}},
        {"scene": ")" + ball_scene_at(out, "k0.json", k0, at) +
                                                  R"(", "output": "key0.png"},
        {"scene": ")" + ball_scene_at(out, "k1.json", k1, at) +
                                                  R"(", "output": "key1.png"},
        {"scene": ")" + ball_scene_at(out, "k2.json", k2, at) +
                                                  R"(", "output": "key2.png"}]})");
    const auto r = clshade("batch " + q(m) + " -o " + q(out.file("o")));
    ASSERT_EQ(r.status, 0) << r.err;
    std::vector<std::string> frames;
    for (int f = 0; f < 5; ++f) {
        const std::string name = out.file("o/walk/walk_00" + std::to_string(f) + ".png");
        ASSERT_TRUE(file_exists(name)) << name;
        frames.push_back(read_file(name));
    }
    EXPECT_FALSE(file_exists(out.file("o/walk/walk_005.png")));
    for (int f = 1; f < 5; ++f)
        EXPECT_NE(frames[f], frames[f - 1])
            << "frames " << f - 1 << " and " << f << " are the same: the camera did not move";
    // Frames 0, 2, 4 sit at t = 0, 1, 2: exactly the keys.
    EXPECT_TRUE(frames[0] == read_file(out.file("o/key0.png")));
    EXPECT_TRUE(frames[2] == read_file(out.file("o/key1.png")));
    EXPECT_TRUE(frames[4] == read_file(out.file("o/key2.png")));
    const json j = report(out.file("o"));
    ASSERT_EQ(j["outputs"].size(), 8u);
    for (int f = 0; f < 5; ++f) EXPECT_EQ(j["outputs"][f]["frame"], f);
    EXPECT_TRUE(j["outputs"][5]["frame"].is_null());
    // ball.json is loaded once for its five frames; each key scene once.
    EXPECT_EQ(j["summary"]["scene_loads"], 4);
    EXPECT_EQ(j["summary"]["scene_cache_hits"], 4);
}

TEST(BatchCli, ShardsTogetherRenderEveryOutputExactlyOnce) {
    TempDir out;
    const std::string m =
        out.write(
            "m.json", R"({"jobs": [
        {"scene": ")" + kData +
                          R"(/ball.json", "output": "a.png", "width": 32, "height": 24},
        {"scene": ")" + kData +
                          R"(/ball.json", "output": "f_#.png", "width": 32, "height": 24,
         "frames": {"count": 5, "camera_path": [{"t": 0, "position": [0, 1.5, 3.5], "look_at": [0, 0.5, 0]},
                                                {"t": 1, "position": [3, 1.5, 0.5], "look_at": [0, 0.5, 0]}]}},
        {"scene": ")" + kData +
                          R"(/ball_phong.json", "output": "b.png", "width": 32, "height": 24}]})");
    std::multiset<int> seen;
    for (int i = 0; i < 3; ++i) {
        const auto r = clshade("batch " + q(m) + " -o " + q(out.file("o")) + " --quiet --shard " +
                               std::to_string(i) + "/3");
        ASSERT_EQ(r.status, 0) << r.err;
        const json j =
            report(out.file("o"), "batch-report.shard-" + std::to_string(i) + "-of-3.json");
        for (const json& e : j["outputs"]) {
            const int index = e["index"];
            EXPECT_EQ(index % 3, i) << e.dump();
            EXPECT_EQ(e["status"], "ok");
            seen.insert(index);
        }
    }
    EXPECT_EQ(seen, (std::multiset<int>{0, 1, 2, 3, 4, 5, 6}));
    for (const char* name :
         {"a.png", "f_0.png", "f_1.png", "f_2.png", "f_3.png", "f_4.png", "b.png"})
        EXPECT_TRUE(file_exists(out.file(std::string("o/") + name))) << name;
    EXPECT_FALSE(file_exists(out.file("o/batch-report.json")));
}

TEST(BatchCli, OutputsOutsideTheFolderAreRefusedBeforeAnythingIsWritten) {
    TempDir dir;
    for (const std::string& bad : {std::string("../escape.png"), dir.file("abs.png")}) {
        const std::string m = dir.write("m.json", R"({"jobs": [
            {"scene": ")" + kData + R"(/ball.json", "output": "fine.png"},
            {"scene": ")" + kData + R"(/ball.json", "output": ")" +
                                                      bad + R"("}]})");
        const auto r = clshade("batch " + q(m) + " -o " + q(dir.file("out")));
        EXPECT_EQ(r.status, 2) << bad;
        EXPECT_NE(r.err.find("jobs[1].output"), std::string::npos) << r.err;
        EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
        EXPECT_FALSE(file_exists(dir.file("out"))) << "nothing is written, not even the folder";
        EXPECT_FALSE(file_exists(dir.file("escape.png")));
        EXPECT_FALSE(file_exists(dir.file("abs.png")));
    }
    const auto r =
        clshade("batch " + q(dir.file("m.json")) + " -o " + q(dir.file("out")) + " --shard 3/3");
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("--shard"), std::string::npos) << r.err;
}

TEST(BatchCli, SkipExistingResumesWithoutRedoingFinishedOutputs) {
    TempDir out;
    const std::string m = out.write("m.json", R"({"jobs": [
        {"scene": ")" + kData + R"(/ball.json", "output": "a.png", "width": 32, "height": 24},
        {"scene": ")" + kData + R"(/ball_phong.json", "output": "b.png", "width": 32, "height": 24},
        {"scene": ")" + kData + R"(/ball.json", "output": "c.exr", "width": 32, "height": 24}]})");
    ASSERT_EQ(clshade("batch " + q(m) + " -o " + q(out.file("o")) + " --quiet").status, 0);
    const std::string c = read_file(out.file("o/c.exr"));
    // "Interrupted": b.png never got written; a.png is marked so a re-render would show.
    ASSERT_EQ(std::remove(out.file("o/b.png").c_str()), 0);
    out.write("o/a.png", "finished earlier");
    const auto r = clshade("batch " + q(m) + " -o " + q(out.file("o")) + " --skip-existing");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_EQ(read_file(out.file("o/a.png")), "finished earlier");
    EXPECT_TRUE(file_exists(out.file("o/b.png")));
    EXPECT_TRUE(read_file(out.file("o/c.exr")) == c);
    const json j = report(out.file("o"));
    EXPECT_EQ(j["outputs"][0]["status"], "skipped");
    EXPECT_EQ(j["outputs"][1]["status"], "ok");
    EXPECT_EQ(j["outputs"][2]["status"], "skipped");
    EXPECT_EQ(j["summary"]["skipped"], 2);
    EXPECT_EQ(j["summary"]["scene_loads"], 1) << "skipped outputs load nothing";
}

TEST(BatchCli, BadManifestExitsTwoWithOneLineNamingTheKey) {
    TempDir dir;
    const std::string m = dir.write("m.json", R"({"jobs": [
        {"scene": "a.json", "output": "a.png"},
        {"scene": "a.json", "output": "b_#.png", "frames": {"count": -3, "camera_path": []}}]})");
    const auto r = clshade("batch " + q(m) + " -o " + q(dir.file("out")));
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("m.json: jobs[1].frames.count"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_FALSE(file_exists(dir.file("out")));
    const auto missing = clshade("batch " + q(dir.file("none.json")) + " -o " + q(dir.file("out")));
    EXPECT_EQ(missing.status, 2);
    EXPECT_NE(missing.err.find("manifest not found"), std::string::npos) << missing.err;
}

}  // namespace
}  // namespace clshade
