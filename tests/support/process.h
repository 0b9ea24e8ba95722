// clshade tests — run a command line and capture its exit status, stdout and stderr.
#pragma once

#include <string>

namespace clshade::testing {

struct ProcessResult {
    int status = -1;  // exit status; 128 + N when killed by signal N
    std::string out, err;
};

// Runs `command` through /bin/sh with stdin from /dev/null.
ProcessResult run_command(const std::string& command);

// A fresh empty folder under the system temp dir, removed by the destructor.
class TempDir {
public:
    TempDir();
    ~TempDir();
    TempDir(const TempDir&) = delete;
    TempDir& operator=(const TempDir&) = delete;
    const std::string& path() const { return path_; }
    std::string file(const std::string& name) const { return path_ + "/" + name; }
    // Writes `text` to file(name) and returns its path.
    std::string write(const std::string& name, const std::string& text) const;

private:
    std::string path_;
};

// False in an AddressSanitizer build (CMakePresets.json asan-ubsan): there a process's peak
// resident set holds ASan's shadow memory, redzones and quarantine, so the tests that bound the
// release build's memory skip those bounds (docs/reliability.md, "Sanitizer builds").
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kMemoryBoundsApply = false;
#else
constexpr bool kMemoryBoundsApply = true;
#endif
#define CLSHADE_SKIP_WITHOUT_MEMORY_BOUNDS()                                                 \
    do {                                                                                     \
        if (!::clshade::testing::kMemoryBoundsApply)                                         \
            GTEST_SKIP() << "peak memory under AddressSanitizer is not the release build's"; \
    } while (0)

std::string read_file(const std::string& path);
bool file_exists(const std::string& path);

}  // namespace clshade::testing
