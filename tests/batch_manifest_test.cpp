// Batch manifests and camera paths (issue 5): interpolation through the keys, frame times,
// frame-number patterns, --shard parsing, and every kind of bad manifest naming its key path.
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "common/errors.h"
#include "host/app/batch.h"
#include "host/app/batch_manifest.h"
#include "host/app/camera_path.h"
#include "tests/support/process.h"

namespace clshade {
namespace {

using testing::TempDir;

std::vector<CameraKey> three_keys() {
    return {
        {0.0, {4, 1, 0}, {0, 0, 0}}, {1.0, {0, 2, 4}, {0, 0.5, 0}}, {3.0, {-4, 1, 0}, {1, 0, 0}}};
}

TEST(CameraPath, FramesAtKeyTimesAreExactlyTheKeys) {
    const auto keys = three_keys();
    for (const CameraKey& k : keys) {
        const CameraPose p = camera_at(keys, k.t);
        EXPECT_EQ(p.position, k.position) << "t = " << k.t;
        EXPECT_EQ(p.look_at, k.look_at) << "t = " << k.t;
    }
}

TEST(CameraPath, BetweenKeysTheCameraMovesAndStaysFinite) {
    const auto keys = three_keys();
    glm::dvec3 previous = camera_at(keys, 0.0).position;
    for (int i = 1; i <= 300; ++i) {
        const CameraPose p = camera_at(keys, 3.0 * i / 300);
        for (int c = 0; c < 3; ++c)
            ASSERT_TRUE(std::isfinite(p.position[c]) && std::isfinite(p.look_at[c]));
        EXPECT_GT(glm::length(p.position - previous), 0.0) << "step " << i;
        previous = p.position;
    }
}

TEST(CameraPath, TangentDirectionIsContinuousAtAnInteriorKey) {
    // Centripetal Catmull-Rom is C1 in its knot parameter: the direction of travel does not jump
    // at a key (the speed in the user's t may, when t-spacing and distance-spacing differ).
    const auto keys = three_keys();
    const double h = 1e-6;
    const glm::dvec3 p = camera_at(keys, 1.0).position;
    const glm::dvec3 left = glm::normalize(p - camera_at(keys, 1.0 - h).position);
    const glm::dvec3 right = glm::normalize(camera_at(keys, 1.0 + h).position - p);
    EXPECT_GT(glm::dot(left, right), 0.9999);
}

TEST(CameraPath, TwoKeysGiveAStraightLine) {
    const std::vector<CameraKey> keys = {{0.0, {0, 0, 0}, {0, 0, -1}},
                                         {2.0, {4, 2, 0}, {4, 2, -1}}};
    for (double t : {0.3, 0.9, 1.5}) {
        const glm::dvec3 p = camera_at(keys, t).position;
        const glm::dvec3 d = glm::normalize(glm::dvec3(4, 2, 0));
        EXPECT_NEAR(glm::length(p - glm::dot(p, d) * d), 0.0, 1e-12) << "t = " << t;
    }
}

TEST(CameraPath, RepeatedKeyPositionHoldsStillWithoutNaN) {
    const std::vector<CameraKey> keys = {
        {0.0, {1, 1, 1}, {0, 0, 0}}, {1.0, {1, 1, 1}, {0, 1, 0}}, {2.0, {3, 1, 1}, {0, 1, 0}}};
    EXPECT_EQ(camera_at(keys, 0.5).position, glm::dvec3(1, 1, 1));
    const CameraPose p = camera_at(keys, 1.5);
    EXPECT_TRUE(std::isfinite(p.position.x) && p.position.x > 1.0 && p.position.x < 3.0);
}

TEST(CameraPath, FrameTimesAreEvenlySpacedOverTheKeyRange) {
    const auto keys = three_keys();
    const std::vector<double> t = frame_times(keys, 7);
    ASSERT_EQ(t.size(), 7u);
    for (int i = 0; i < 7; ++i) EXPECT_DOUBLE_EQ(t[static_cast<size_t>(i)], 0.5 * i);
    EXPECT_EQ(frame_times(keys, 1), std::vector<double>{0.0});
}

TEST(FramePattern, HashRunBecomesTheZeroPaddedFrameNumber) {
    EXPECT_EQ(expand_frame_pattern("walk_####.png", 7), "walk_0007.png");
    EXPECT_EQ(expand_frame_pattern("f#.exr", 12), "f12.exr");
    EXPECT_EQ(expand_frame_pattern("shots/a_###/x.png", 3), "shots/a_003/x.png");
}

TEST(Shard, ParsesIOfNAndRefusesTheRest) {
    EXPECT_EQ(parse_shard("2/5").index, 2u);
    EXPECT_EQ(parse_shard("2/5").count, 5u);
    EXPECT_EQ(parse_shard("").count, 1u);
    for (const char* bad : {"5/5", "1/0", "-1/3", "a/b", "3", "1/2/3", " 1/2"})
        EXPECT_THROW(parse_shard(bad), InputError) << bad;
    EXPECT_EQ(batch_report_name(parse_shard("1/4")), "batch-report.shard-1-of-4.json");
    EXPECT_EQ(batch_report_name(parse_shard("")), "batch-report.json");
}

TEST(BatchManifest, FlattensJobsAndFramesInOrderWithPathsAgainstTheManifestFolder) {
    TempDir dir;
    const std::string path = dir.write("m.json", R"({"jobs": [
        {"scene": "a.json", "output": "a.png"},
        {"scene": "sub/b.json", "output": "shots/b_##.exr", "width": 32, "height": 24, "exposure": -1,
         "frames": {"count": 3, "camera_path": [{"t": 0, "position": [0, 0, 5], "look_at": [0, 0, 0]},
                                                 {"t": 2, "position": [5, 0, 0], "look_at": [0, 0, 0]}]}},
        {"scene": "/abs/c.obj", "output": "./c.jpg"}]})");
    const BatchManifest m = read_manifest(path);
    ASSERT_EQ(m.jobs.size(), 3u);
    EXPECT_EQ(m.jobs[0].scene, dir.path() + "/a.json");
    EXPECT_EQ(m.jobs[1].scene, dir.path() + "/sub/b.json");
    EXPECT_EQ(m.jobs[2].scene, "/abs/c.obj");
    EXPECT_EQ(m.jobs[1].width, 32);
    EXPECT_EQ(m.jobs[1].exposure, -1.0f);
    ASSERT_EQ(m.outputs.size(), 5u);
    const char* names[] = {"a.png", "shots/b_00.exr", "shots/b_01.exr", "shots/b_02.exr", "c.jpg"};
    for (size_t i = 0; i < 5; ++i) {
        EXPECT_EQ(m.outputs[i].index, i);
        EXPECT_EQ(m.outputs[i].output, names[i]);
    }
    EXPECT_EQ(m.outputs[2].frame, 1);
    EXPECT_TRUE(m.outputs[2].has_pose);
    EXPECT_FALSE(m.outputs[0].has_pose);
    EXPECT_EQ(m.outputs[3].pose.position, glm::dvec3(5, 0, 0));  // the last frame is the last key
}

struct BadManifest {
    const char* text;
    const char* place;     // expected InputError::place()
    const char* fragment;  // expected in what()
};

class BadManifestTest : public ::testing::TestWithParam<BadManifest> {};

TEST_P(BadManifestTest, NamesTheKeyPath) {
    TempDir dir;
    const std::string path = dir.write("m.json", GetParam().text);
    try {
        read_manifest(path);
        FAIL() << "accepted: " << GetParam().text;
    } catch (const InputError& e) {
        EXPECT_EQ(e.file(), path);
        EXPECT_EQ(e.place(), GetParam().place) << e.what();
        EXPECT_NE(std::string(e.what()).find(GetParam().fragment), std::string::npos) << e.what();
    }
}

#define KEYS R"("camera_path": [{"t": 0, "position": [0, 0, 5], "look_at": [0, 0, 0]}])"
INSTANTIATE_TEST_SUITE_P(
    Batch, BadManifestTest,
    ::testing::Values(
        BadManifest{R"({"jobs": [)", "line 1, column 11", "not valid JSON"},
        BadManifest{R"([1, 2])", "", "expected an object"},
        BadManifest{R"({"jobs": []})", "jobs", "at least one job"},
        BadManifest{R"({"job": []})", "job", "unknown key"},
        BadManifest{R"({"jobs": [{"scene": "a.json", "output": "a.png", "sceen": 1}]})",
                    "jobs[0].sceen", "unknown key"},
        BadManifest{R"({"jobs": [{"output": "a.png"}]})", "jobs[0].scene", "required"},
        BadManifest{R"({"jobs": [{"scene": "a.json", "output": "a.png", "width": "64"}]})",
                    "jobs[0].width", "expected a number"},
        BadManifest{R"({"jobs": [{"scene": "a.json", "output": "a.png", "height": 20000}]})",
                    "jobs[0].height", "from 1 to 16384"},
        BadManifest{R"({"jobs": [{"scene": "a.json", "output": "a.png", "width": 6.5}]})",
                    "jobs[0].width", "integer"},
        BadManifest{R"({"jobs": [{"scene": "a.json", "output": "a.png", "exposure": 100}]})",
                    "jobs[0].exposure", "[-64, 64]"},
        BadManifest{R"({"jobs": [{"scene": "a.json", "output": "a.png", "output": "b.png"}]})",
                    "jobs[0].output", "duplicate key"},
        BadManifest{R"({"jobs": [{"scene": "a.json", "output": "a.tga"}]})", "jobs[0].output",
                    "unsupported output format"},
        BadManifest{R"({"jobs": [{"scene": "a.json", "output": "../a.png"}]})", "jobs[0].output",
                    "leaves the output folder"},
        BadManifest{R"({"jobs": [{"scene": "a.json", "output": "x/../../a.png"}]})",
                    "jobs[0].output", "leaves the output folder"},
        BadManifest{R"({"jobs": [{"scene": "a.json", "output": "/tmp/a.png"}]})", "jobs[0].output",
                    "absolute path"},
        BadManifest{
            R"({"jobs": [{"scene": "a.json", "output": "a.png"}, {"scene": "b.json", "output": "./a.png"}]})",
            "jobs[1].output", "also written by jobs[0]"},
        BadManifest{R"({"jobs": [{"scene": "a.json", "output": "a.png"},
                                 {"scene": "a.json", "output": "b.png", "frames": {"count": 0, )" KEYS
                    "}}]}",
                    "jobs[1].frames.count", "from 1 to"},
        BadManifest{
            R"({"jobs": [{"scene": "a.json", "output": "a.png", "frames": {"count": 2, )" KEYS
            "}}]}",
            "jobs[0].output", "frame-number pattern"},
        BadManifest{
            R"({"jobs": [{"scene": "a.json", "output": "a_#_#.png", "frames": {"count": 2, )" KEYS
            "}}]}",
            "jobs[0].output", "more than one run"},
        BadManifest{
            R"({"jobs": [{"scene": "a.json", "output": "a_#.png", "frames": {"count": 2}}]})",
            "jobs[0].frames.camera_path", "required"},
        BadManifest{
            R"({"jobs": [{"scene": "a.json", "output": "a_#.png", "frames": {"count": 2, "camera_path": []}}]})",
            "jobs[0].frames.camera_path", "at least one key"},
        BadManifest{
            R"({"jobs": [{"scene": "a.json", "output": "a_#.png", "frames": {"count": 2, "camera_path": [
                        {"t": 1, "position": [0, 0, 5], "look_at": [0, 0, 0]},
                        {"t": 1, "position": [0, 1, 5], "look_at": [0, 0, 0]}]}}]})",
            "jobs[0].frames.camera_path[1].t", "greater than the previous"},
        BadManifest{
            R"({"jobs": [{"scene": "a.json", "output": "a_#.png", "frames": {"count": 2, "camera_path": [
                        {"t": 0, "position": [0, 0, 5], "look_at": [0, 0]}]}}]})",
            "jobs[0].frames.camera_path[0].look_at", "3 numbers"},
        BadManifest{
            R"({"jobs": [{"scene": "a.json", "output": "a_#.png", "frames": {"count": 2, "camera_path": [
                        {"t": 0, "position": [1, 2, 3], "look_at": [1, 2, 3]}]}}]})",
            "jobs[0].frames.camera_path[0].look_at", "must differ"},
        BadManifest{
            R"({"jobs": [{"scene": "a.json", "output": "a_#.png", "frames": {"count": 3, "camera_path": [
                        {"t": 0, "position": [-1, 0, 0], "look_at": [1, 0, 0]},
                        {"t": 1, "position": [1, 0, 0], "look_at": [-1, 0, 0]}]}}]})",
            "jobs[0].frames.camera_path", "frame 1"},
        BadManifest{
            R"({"jobs": [{"scene": "a.json", "output": "a_#.png", "frames": {"count": 2, "fps": 24, )" KEYS
            "}}]}",
            "jobs[0].frames.fps", "unknown key"}));
#undef KEYS

// manifest_fuzzer: each job may have a million frames, but nothing limited the manifest, so 760
// bytes of JSON (six such jobs) made read_manifest hold six million outputs (gigabytes, and a
// timeout under the fuzzer). Now a million images in all; the job that goes past it is named.
TEST(FuzzRegression, ManifestImagesAreLimitedInAll) {
    TempDir dir;
    const std::string keys =
        R"("camera_path": [{"t": 0, "position": [0, 0, 5], "look_at": [0, 0, 0]},
                           {"t": 1, "position": [5, 0, 0], "look_at": [0, 0, 0]}])";
    const std::string path = dir.write(
        "m.json",
        R"({"jobs": [{"scene": "a.json", "output": "a_######.png", "frames": {"count": )" +
            std::to_string(kMaxFramesPerJob) + ", " + keys +
            R"(}}, {"scene": "a.json", "output": "b.png"}]})");
    try {
        read_manifest(path);
        FAIL() << "a manifest of " << kMaxOutputs + 1 << " images was accepted";
    } catch (const InputError& e) {
        EXPECT_EQ(e.file(), path);
        EXPECT_EQ(e.place(), "jobs[1]");
        EXPECT_NE(std::string(e.what()).find("more than 1000000 in all"), std::string::npos)
            << e.what();
    }
    // Exactly the limit is accepted.
    const std::string ok = dir.write(
        "ok.json",
        R"({"jobs": [{"scene": "a.json", "output": "a_######.png", "frames": {"count": )" +
            std::to_string(kMaxFramesPerJob - 1) + ", " + keys +
            R"(}}, {"scene": "a.json", "output": "b.png"}]})");
    EXPECT_EQ(read_manifest(ok).outputs.size(), kMaxOutputs);
}

}  // namespace
}  // namespace clshade
