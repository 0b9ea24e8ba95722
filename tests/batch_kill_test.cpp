// After a kill (issue 16): a batch (or render) killed mid-write leaves the temporary it was
// writing; the next run over the same folder removes the stale temporaries of clshade processes
// that are gone, leaves a live process's (another shard's) alone, and says how many it removed.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/files.h"
#include "tests/support/process.h"

namespace clshade {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

const std::string kBin = CLSHADE_BINARY;
const std::string kBall = std::string(CLSHADE_TEST_DATA) + "/batch/ball.json";

std::vector<std::string> temporaries(const std::string& dir) {
    std::vector<std::string> out;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
        long pid = 0;
        if (parse_temp_name(e.path().filename().string(), pid)) out.push_back(e.path().string());
    }
    return out;
}

// Starts `args` in the background with stdout/stderr to /dev/null; returns its pid.
pid_t spawn(const std::vector<std::string>& args) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const pid_t pid = fork();
    if (pid == 0) {
        FILE* null = std::fopen("/dev/null", "w");
        if (null) {
            dup2(fileno(null), 1);
            dup2(fileno(null), 2);
        }
        execv(argv[0], argv.data());
        _exit(127);
    }
    return pid;
}

// A pid that no process has now: a child that has exited and been reaped.
long dead_pid() {
    const pid_t p = fork();
    if (p == 0) _exit(0);
    waitpid(p, nullptr, 0);
    return p;
}

// 24 frames of the ball at 1024x768 EXR with every AOV: each takes a while to write.
std::string heavy_manifest(const TempDir& dir) {
    return dir.write("m.json", R"({"jobs": [{"scene": ")" + kBall +
                                   R"(", "output": "f/frame_####.exr", "width": 1024, "height": 768,
        "frames": {"count": 24, "camera_path": [
          {"t": 0, "position": [0, 1.5, 3.5], "look_at": [0, 0.5, 0]},
          {"t": 1, "position": [3.5, 1.5, 0], "look_at": [0, 0.5, 0]}]}}]})");
}

TEST(BatchKill, ARerunRemovesWhatAKilledBatchLeft) {
    TempDir work, out;
    const std::string m = heavy_manifest(work);
    const pid_t pid = spawn({kBin, "batch", m, "-o", out.path(), "--quiet"});
    // Wait until it is writing a frame, then kill it without warning.
    bool writing = false;
    for (int i = 0; i < 600 && !writing; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        writing = fs::is_directory(out.file("f")) && !temporaries(out.path()).empty();
    }
    ASSERT_TRUE(writing) << "the batch never started writing";
    ::kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    ASSERT_TRUE(WIFSIGNALED(status));
    const std::vector<std::string> left = temporaries(out.path());
    ASSERT_FALSE(left.empty())
        << "a kill mid-write leaves the temporary (what this issue is about)";

    const auto r =
        testing::run_command(kBin + " batch '" + m + "' -o '" + out.path() + "' --skip-existing");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(temporaries(out.path()).empty()) << "stale temporaries are still there";
    const nlohmann::json rep =
        nlohmann::json::parse(testing::read_file(out.file("batch-report.json")));
    EXPECT_EQ(rep["summary"]["stale_temporaries_removed"].get<size_t>(), left.size());
    EXPECT_NE(r.out.find("removed " + std::to_string(left.size()) + " stale temporar"),
              std::string::npos)
        << r.out;
    for (int f = 0; f < 24; ++f) {
        char name[32];
        std::snprintf(name, sizeof name, "f/frame_%04d.exr", f);
        EXPECT_TRUE(testing::file_exists(out.file(name))) << name;
    }
}

TEST(BatchKill, ALiveShardsTemporaryIsLeftAlone) {
    // Two shards share a folder and one was killed: its temporary (a gone pid) goes, the other
    // shard's (a live pid: a process this test keeps running) stays, as do files that only
    // look alike.
    TempDir work, out;
    const pid_t live = spawn({"/bin/sleep", "30"});
    const long gone = dead_pid();
    fs::create_directories(out.file("f"));
    const std::string dead_tmp =
        out.write("f/.frame_0003.clshade-tmp-" + std::to_string(gone) + "-0.exr", "partial");
    const std::string live_tmp =
        out.write("f/.frame_0004.clshade-tmp-" + std::to_string(live) + "-2.exr", "in progress");
    const std::string old_style =
        out.write(".frame_0005.clshade-tmp-" + std::to_string(gone) + ".exr", "round 1 name");
    const std::string lookalike = out.write("f/clshade-tmp-notes.txt", "mine");
    const std::string m = work.write(
        "m.json", R"({"jobs": [{"scene": ")" + kBall + R"(", "output": "f/frame_0001.png"}]})");
    const auto r =
        testing::run_command(kBin + " batch '" + m + "' -o '" + out.path() + "' --shard 0/2");
    EXPECT_EQ(r.status, 0) << r.err;
    EXPECT_FALSE(testing::file_exists(dead_tmp));
    EXPECT_FALSE(testing::file_exists(old_style));
    EXPECT_TRUE(testing::file_exists(live_tmp)) << "another shard's temporary was removed";
    EXPECT_TRUE(testing::file_exists(lookalike));
    ::kill(live, SIGKILL);
    waitpid(live, nullptr, 0);
}

TEST(BatchKill, RenderRemovesOnlyItsOwnFilesStaleTemporaries) {
    TempDir out;
    const long gone = dead_pid();
    const std::string mine = out.write(".ball.clshade-tmp-" + std::to_string(gone) + "-1.png", "x");
    const std::string other =
        out.write(".other.clshade-tmp-" + std::to_string(gone) + "-1.png", "x");
    const auto r =
        testing::run_command(kBin + " render '" + kBall + "' -o '" + out.file("ball.png") + "'");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_FALSE(testing::file_exists(mine));
    EXPECT_TRUE(testing::file_exists(other)) << "render touches only its own file's temporaries";
    EXPECT_NE(r.err.find("removed 1 stale temporary"), std::string::npos) << r.err;
}

TEST(BatchKill, TemporaryNamesAreRecognised) {
    long pid = 0;
    EXPECT_TRUE(parse_temp_name(".frame_0013.clshade-tmp-9760.exr", pid));
    EXPECT_EQ(pid, 9760);
    EXPECT_TRUE(parse_temp_name(".a.b.clshade-tmp-42-7.png", pid));
    EXPECT_EQ(pid, 42);
    EXPECT_TRUE(parse_temp_name(".report.clshade-tmp-5-0", pid));
    EXPECT_FALSE(parse_temp_name("frame.clshade-tmp-42-7.png", pid));  // not hidden: not ours
    EXPECT_FALSE(parse_temp_name(".frame.clshade-tmp-x.exr", pid));
    EXPECT_FALSE(parse_temp_name(".frame.clshade-tmp-12-.exr", pid));
    EXPECT_FALSE(parse_temp_name(".frame.clshade-tmp-0-1.exr", pid));
    const std::string fresh = fs::path(temp_path_beside("/x/y/frame.exr")).filename().string();
    EXPECT_TRUE(parse_temp_name(fresh, pid)) << fresh;
    EXPECT_EQ(pid, static_cast<long>(::getpid()));
}

}  // namespace
}  // namespace clshade
