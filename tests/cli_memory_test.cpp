// Tiled frames (issue 8): a frame's peak memory is one band's working set plus what cannot be
// banded (the visibility buffer, 4 bytes a pixel, and the scene), not the whole frame's G-buffer
// and AOV planes. Measured as the child process's peak resident set (getrusage of the child).
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include "tests/support/process.h"

namespace clshade {
namespace {

// Runs argv, returns {exit status, peak RSS in MiB}.
std::pair<int, double> run_measured(const std::vector<std::string>& args) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const pid_t pid = fork();
    if (pid == 0) {
        FILE* null = std::fopen("/dev/null", "w");
        if (null) dup2(fileno(null), 1);
        execv(argv[0], argv.data());
        _exit(127);
    }
    int status = 0;
    struct rusage ru {};
    wait4(pid, &status, 0, &ru);
    return {WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status),
            ru.ru_maxrss / 1024.0};
}

TEST(CliMemory, A4kRenderWithEveryAovStaysUnder800MiB) {
    CLSHADE_SKIP_WITHOUT_MEMORY_BOUNDS();
    // Round 1 held the whole frame several times over: 2.4 GB peak for this command.
    testing::TempDir dir;
    const auto [status, mib] = run_measured(
        {CLSHADE_BINARY, "render", std::string(CLSHADE_SOURCE_DIR) + "/examples/showroom.json",
         "-o", dir.file("4k.exr"), "--aov", "--width", "3840", "--height", "2160"});
    ASSERT_EQ(status, 0);
    EXPECT_LT(mib, 800.0) << "peak RSS " << mib << " MiB";
    EXPECT_TRUE(testing::file_exists(dir.file("4k.exr")));
}

}  // namespace
}  // namespace clshade
