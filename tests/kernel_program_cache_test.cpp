// ClRuntime::program's on-disk binary cache (host/cl_runtime.cpp): a second runtime loads the
// binary instead of compiling, and a damaged entry falls back to a source build and is replaced.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "host/gpu/cl_runtime.h"
#include "host/gpu/shader.h"

namespace clshade {
namespace {

namespace fs = std::filesystem;

// A small program of its own (the benchmarks' naive kernel on the common files).
const std::vector<std::string> kFiles = [] {
    std::vector<std::string> f = common_kernel_files();
    f.push_back("naive.cl");
    return f;
}();

std::vector<fs::path> entries(const fs::path& dir) {
    std::vector<fs::path> out;
    for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path());
    return out;
}

class ProgramCache : public ::testing::Test {
protected:
    void SetUp() override {
        dir_ = fs::temp_directory_path() /
               ("clshade-cache-test-" +
                std::to_string(::testing::UnitTest::GetInstance()->random_seed()) + "-" +
                ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(dir_);
        setenv("CLSHADE_CACHE_DIR", dir_.c_str(), 1);
    }
    void TearDown() override {
        setenv("CLSHADE_CACHE_DIR", CLSHADE_TEST_PROGRAM_CACHE, 1);  // back to the suite's cache
        fs::remove_all(dir_);
    }
    fs::path dir_;
};

TEST_F(ProgramCache, SecondRuntimeLoadsTheStoredBinary) {
    {
        ClRuntime rt;
        rt.program(kFiles, "");
        EXPECT_EQ(rt.cache_hits(), 0);
    }
    ASSERT_EQ(entries(dir_).size(), 1u);  // one whole file, no temporaries left behind
    EXPECT_EQ(entries(dir_)[0].extension(), ".clbin");
    ClRuntime rt;
    cl::Program& p = rt.program(kFiles, "");
    EXPECT_EQ(rt.cache_hits(), 1);
    cl::Kernel k(p, "shade_naive");  // the loaded program is usable
    EXPECT_EQ(k.getInfo<CL_KERNEL_NUM_ARGS>(), 10u);
}

TEST_F(ProgramCache, OptionsAreMissesOfTheirOwn) {
    {
        ClRuntime rt;
        rt.program(kFiles, "");
    }
    ClRuntime rt;
    rt.program(kFiles, "-DCLS_SPECULAR_PHONG");
    EXPECT_EQ(rt.cache_hits(), 0);
    EXPECT_EQ(entries(dir_).size(), 2u);
}

TEST_F(ProgramCache, CorruptEntryFallsBackToSourceAndIsReplaced) {
    {
        ClRuntime rt;
        rt.program(kFiles, "");
    }
    ASSERT_EQ(entries(dir_).size(), 1u);
    const fs::path entry = entries(dir_)[0];
    const auto good_size = fs::file_size(entry);
    {
        std::fstream f(entry, std::ios::in | std::ios::out | std::ios::binary);
        f.seekp(static_cast<std::streamoff>(good_size / 2));
        f.put('\x5a').put('\xa5').put('\x00');  // flip bytes in the middle: checksum must fail
    }
    {
        ClRuntime rt;
        cl::Program& p = rt.program(kFiles, "");
        EXPECT_EQ(rt.cache_hits(), 0);
        cl::Kernel k(p, "shade_naive");
    }
    fs::resize_file(entry, 10);  // truncated: also a miss, never a crash
    {
        ClRuntime rt;
        rt.program(kFiles, "");
        EXPECT_EQ(rt.cache_hits(), 0);
    }
    EXPECT_EQ(fs::file_size(entry), good_size);  // rewritten whole
    ClRuntime rt;
    rt.program(kFiles, "");
    EXPECT_EQ(rt.cache_hits(), 1);
}

}  // namespace
}  // namespace clshade
