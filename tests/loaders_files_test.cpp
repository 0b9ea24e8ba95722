// common/files.h: the atomic write every writer shares (SPEC §4: "an output file appears whole
// or not at all"), its temporary's name, and lower_extension. The failures are ones that happen
// as root too: a writer that throws after creating the temporary, a rename onto a non-empty
// folder, a file-size limit reached mid-write (RLIMIT_FSIZE), a writer that writes nothing.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/errors.h"
#include "common/files.h"
#include "tests/support/process.h"

namespace clshade {
namespace {

namespace fs = std::filesystem;
using testing::read_file;
using testing::TempDir;

std::vector<std::string> temporaries_in(const std::string& dir) {
    std::vector<std::string> found;
    for (const auto& e : fs::directory_iterator(dir)) {
        const std::string name = e.path().filename().string();
        if (name.size() > 1 && name[0] == '.' && name.find(".clshade-tmp-") != std::string::npos)
            found.push_back(name);
    }
    return found;
}

void put(const std::string& path, const std::string& bytes) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

TEST(Files, LowerExtension) {
    EXPECT_EQ(lower_extension("a/B.EXR"), ".exr");
    EXPECT_EQ(lower_extension("x.JpEg"), ".jpeg");
    EXPECT_EQ(lower_extension("dir.d/noext"), "");
    EXPECT_EQ(lower_extension("archive.tar.GZ"), ".gz");
    EXPECT_EQ(lower_extension(""), "");
}

TEST(Files, TheTemporaryIsAHiddenSiblingWithTheSameExtension) {
    const std::string pid = std::to_string(::getpid());
    const fs::path a = temp_path_beside("/some/dir/render.exr");
    const fs::path b = temp_path_beside("/some/dir/render.exr");
    EXPECT_EQ(a.parent_path(), fs::path("/some/dir"));  // same folder: rename cannot cross devices
    EXPECT_EQ(a.extension(), ".exr");                   // format-by-extension writers still work
    const std::string name = a.filename().string();
    EXPECT_EQ(name.rfind(".render.clshade-tmp-" + pid + "-", 0), 0u) << name;
    EXPECT_NE(a, b);  // each write its own temporary
    EXPECT_EQ(fs::path(temp_path_beside("plain.png")).parent_path(), fs::path(""));
}

TEST(Files, WriteAtomicallyReplacesTheTargetThroughATemporary) {
    TempDir dir;
    const std::string path = dir.file("out.bin");
    put(path, "old contents");
    std::string seen_tmp;
    write_atomically(path, [&](const std::string& tmp) {
        seen_tmp = tmp;
        EXPECT_EQ(fs::path(tmp).parent_path(), fs::path(path).parent_path());
        EXPECT_EQ(read_file(path), "old contents");  // untouched while the new one is written
        put(tmp, "new contents");
    });
    EXPECT_EQ(read_file(path), "new contents");
    EXPECT_FALSE(seen_tmp.empty());
    EXPECT_FALSE(fs::exists(seen_tmp));
    EXPECT_TRUE(temporaries_in(dir.path()).empty());

    write_file_atomically(path, std::string("\0binary\xff", 8));
    EXPECT_EQ(read_file(path), std::string("\0binary\xff", 8));
    EXPECT_TRUE(temporaries_in(dir.path()).empty());
}

TEST(Files, AWriterThatThrowsAfterCreatingTheTemporaryLeavesNothing) {
    TempDir dir;
    const std::string path = dir.file("out.txt");
    put(path, "keep me");
    std::string seen_tmp;
    try {
        write_atomically(path, [&](const std::string& tmp) {
            seen_tmp = tmp;
            put(tmp, "half a file");
            ASSERT_TRUE(fs::exists(tmp));
            throw std::runtime_error("writer failed");
        });
        ADD_FAILURE() << "the writer's exception did not propagate";
    } catch (const std::runtime_error& e) {
        EXPECT_STREQ(e.what(), "writer failed");  // the writer's own error, unchanged
    }
    EXPECT_EQ(read_file(path), "keep me");
    EXPECT_FALSE(seen_tmp.empty());
    EXPECT_FALSE(fs::exists(seen_tmp));
    EXPECT_TRUE(temporaries_in(dir.path()).empty());
}

TEST(Files, AFailedRenameLeavesTheTargetAndNoTemporary) {
    TempDir dir;
    // The target is a non-empty folder: rename(2) of a file onto it fails (EISDIR), as root too.
    const std::string path = dir.file("out.dat");
    const std::string inner = dir.write("out.dat/inside.txt", "inside");
    try {
        write_file_atomically(path, "new bytes", "cannot write the thing");
        ADD_FAILURE() << "a rename onto a folder did not fail";
    } catch (const InputError& e) {
        EXPECT_EQ(e.file(), path);
        EXPECT_NE(std::string(e.what()).find("cannot write the thing"), std::string::npos)
            << e.what();
    }
    EXPECT_TRUE(fs::is_directory(path));
    EXPECT_EQ(read_file(inner), "inside");
    EXPECT_TRUE(temporaries_in(dir.path()).empty());
}

TEST(Files, AWriterThatWritesNothingFailsInsteadOfSucceeding) {
    TempDir dir;
    const std::string path = dir.file("out.txt");
    put(path, "keep me");
    EXPECT_THROW(write_atomically(path, [](const std::string&) {}), InputError);
    EXPECT_EQ(read_file(path), "keep me");
    EXPECT_TRUE(temporaries_in(dir.path()).empty());
}

// RLIMIT_FSIZE with SIGXFSZ ignored: a write past the limit fails with EFBIG, the disk filling up
// mid-write. Restored on scope exit.
class FileSizeLimit {
public:
    explicit FileSizeLimit(rlim_t bytes) {
        getrlimit(RLIMIT_FSIZE, &old_);
        old_handler_ = std::signal(SIGXFSZ, SIG_IGN);
        rlimit r = old_;
        r.rlim_cur = bytes;
        ok_ = setrlimit(RLIMIT_FSIZE, &r) == 0;
    }
    ~FileSizeLimit() {
        setrlimit(RLIMIT_FSIZE, &old_);
        std::signal(SIGXFSZ, old_handler_);
    }
    bool ok() const { return ok_; }

private:
    rlimit old_{};
    void (*old_handler_)(int) = nullptr;
    bool ok_ = false;
};

TEST(Files, AWriteThatRunsOutOfSpaceLeavesTheTargetAndNoTemporary) {
    TempDir dir;
    const std::string path = dir.file("cache.clbin");
    put(path, "the old binary");
    const std::string big(1 << 20, 'x');
    bool threw = false;
    {
        FileSizeLimit limit(64 * 1024);
        ASSERT_TRUE(limit.ok());
        try {
            write_file_atomically(path, big, "cannot write the cache");
        } catch (const InputError& e) {
            threw = true;
            EXPECT_EQ(e.file(), path);
        }
    }
    EXPECT_TRUE(threw) << "a write past the file-size limit did not fail";
    EXPECT_EQ(read_file(path), "the old binary");
    EXPECT_TRUE(temporaries_in(dir.path()).empty());
    // Without the limit the same write goes through whole.
    write_file_atomically(path, big);
    EXPECT_EQ(read_file(path).size(), big.size());
}

}  // namespace
}  // namespace clshade
