// clshade-bench's verdict: a benchmark whose check fails makes the whole run exit non-zero and
// name the failing "<case>/<impl>". Proven with a deliberately wrong kernel: kernels/ copied to a
// temporary folder, Lambert's cosine scaled by 0.99 (a 1% error, ten times the 1e-3 tolerance),
// loaded through CLSHADE_KERNEL_DIR (host/gpu/kernel_sources.cpp). The unmodified copy, loaded
// the same way, is the control: the one difference between the two runs is the broken line.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/process.h"

namespace clshade {
namespace {

namespace fs = std::filesystem;
using testing::run_command;
using testing::TempDir;

// One fast checked case: the shade kernel against the reference on 2^20 points and one light.
const char* const kCase = "point/1/kernel";

[[maybe_unused]] std::string q(const std::string& s) { return "'" + s + "'"; }

std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

testing::ProcessResult run_bench(const std::string& kernel_dir) {
#ifdef CLSHADE_BENCH_BINARY
    return run_command("CLSHADE_KERNEL_DIR=" + q(kernel_dir) + " " + q(CLSHADE_BENCH_BINARY) +
                       " --benchmark_filter='^" + kCase + "/' --benchmark_min_time=0.01" +
                       " --benchmark_color=false");
#else
    (void)kernel_dir;
    return {};
#endif
}

// Copies kernels/ (subfolders included) into dir/name.
fs::path copy_kernels(const TempDir& dir, const std::string& name) {
    const fs::path to = fs::path(dir.path()) / name;
    fs::copy(fs::path(CLSHADE_SOURCE_DIR) / "kernels", to, fs::copy_options::recursive);
    return to;
}

// Finds the definition of diffuse_term (Lambert's max(0, N·vL)) in whichever kernel file holds it
// and scales what it returns by 0.99. Returns the file it changed, empty when there was no match.
std::string break_lambert_term(const fs::path& kernels, std::string& why) {
    // `... diffuse_term(<params>) { return <expr>; }`, the body possibly over several lines.
    const std::regex definition(R"((diffuse_term\s*\([^()]*\)\s*\{\s*return\s+)([^;]+);)");
    std::vector<std::string> hits;
    for (const auto& entry : fs::recursive_directory_iterator(kernels)) {
        if (!entry.is_regular_file()) continue;
        const std::string ext = entry.path().extension().string();
        if (ext != ".h" && ext != ".cl") continue;
        const std::string text = slurp(entry.path());
        std::smatch m;
        if (!std::regex_search(text, m, definition)) continue;
        hits.push_back(entry.path().string());
        const std::string broken = text.substr(0, size_t(m.position(0))) + m[1].str() + "(" +
                                   m[2].str() + ") * 0.99f;" +
                                   text.substr(size_t(m.position(0) + m.length(0)));
        std::ofstream(entry.path(), std::ios::binary | std::ios::trunc) << broken;
    }
    if (hits.size() != 1) {
        why = hits.empty() ? "no kernel file under " + kernels.string() +
                                 " defines `diffuse_term(...) { return ...; }`: the Lambert term "
                                 "moved or was renamed; point this test at its new place"
                           : "diffuse_term is defined in " + std::to_string(hits.size()) + " files";
        return "";
    }
    return hits[0];
}

TEST(BenchVerdict, AFailedCheckExitsNonZeroAndNamesTheCase) {
#ifndef CLSHADE_BENCH_BINARY
    GTEST_SKIP() << "clshade-bench is not built (CLSHADE_BUILD_BENCH off)";
#endif
    TempDir dir;

    // Control: the same kernels, loaded from disk the same way, pass and exit 0.
    const fs::path good = copy_kernels(dir, "good");
    const auto ok = run_bench(good.string());
    EXPECT_EQ(ok.status, 0) << ok.out << ok.err;
    EXPECT_NE(ok.out.find(kCase), std::string::npos) << "the case did not run:\n"
                                                     << ok.out << ok.err;
    EXPECT_EQ(ok.out.find("FAILED"), std::string::npos) << ok.out;
    EXPECT_EQ(ok.err.find("FAILED"), std::string::npos) << ok.err;

    // The broken copy: the check fails, the run exits 1 and says which check.
    const fs::path bad = copy_kernels(dir, "bad");
    std::string why;
    const std::string changed = break_lambert_term(bad, why);
    ASSERT_FALSE(changed.empty()) << why;
    ASSERT_NE(slurp(changed).find(") * 0.99f;"), std::string::npos);
    const auto fail = run_bench(bad.string());
    EXPECT_EQ(fail.status, 1) << fail.out << fail.err;
    const std::string named = std::string("FAILED ") + kCase + ": disagrees with the reference";
    EXPECT_NE(fail.err.find(named), std::string::npos) << "stderr:\n" << fail.err;
    EXPECT_NE(fail.err.find("1 check failed"), std::string::npos) << fail.err;
    EXPECT_NE(fail.out.find(named), std::string::npos) << "summary:\n" << fail.out;  // the summary
}

}  // namespace
}  // namespace clshade

namespace clshade {
namespace {

TEST(BenchFormat, JsonFormatPrintsOnlyJsonOnStdout) {
    // Google Benchmark's compare.py reads `--benchmark_format=json` from stdout: the clshade
    // summary must not be mixed into it (it goes to stderr then).
#ifndef CLSHADE_BENCH_BINARY
    GTEST_SKIP() << "clshade-bench is not built (CLSHADE_BUILD_BENCH off)";
#else
    const auto r = testing::run_command("'" + std::string(CLSHADE_BENCH_BINARY) +
                                        "' --benchmark_filter='^point/1/kernel/' "
                                        "--benchmark_min_time=0.01 --benchmark_format=json");
    ASSERT_EQ(r.status, 0) << r.err;
    nlohmann::json j;
    ASSERT_NO_THROW(j = nlohmann::json::parse(r.out)) << r.out;
    ASSERT_EQ(j["benchmarks"].size(), 1u);
    EXPECT_EQ(j["benchmarks"][0]["name"], "point/1/kernel/real_time");
    EXPECT_GT(j["benchmarks"][0]["items_per_second"].get<double>(), 0.0);
    EXPECT_NE(r.err.find("Summary:"), std::string::npos) << "the summary goes to stderr";
#endif
}

}  // namespace
}  // namespace clshade
