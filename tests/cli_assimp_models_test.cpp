// Real exporters' OBJ files (issue 10): every OBJ of Debian's assimp-testmodels either loads
// (`clshade info --json` exits 0 with valid JSON) or is refused cleanly (exit 2, one line on
// stderr naming the file) — never an internal error or a crash — and the triangle count of every
// well-formed one equals `assimp info -tri`'s face count (Debian's assimp-utils).
#include <gtest/gtest.h>

#include <filesystem>
#include <map>
#include <regex>

#include <nlohmann/json.hpp>

#include "tests/support/process.h"

namespace clshade {
namespace {

namespace fs = std::filesystem;
const std::string kModels = "/usr/share/assimp/models/OBJ";

// Files whose triangle count is allowed to differ from assimp's, and why.
const std::map<std::string, std::string> kNotWellFormed = {
    // One face of 936 vertices that winds the same square 234 times: self-overlapping, so no
    // triangulation is right. assimp fans it into 934 triangles; clshade's ear clipping cuts
    // 468 (its ears of zero area are dropped).
    {"box_longline.obj", "a self-overlapping 936-gon"},
};

TEST(AssimpModels, EveryObjLoadsOrIsRefusedCleanlyAndCountsAgree) {
    if (!fs::is_directory(kModels))
        FAIL() << "Debian's assimp-testmodels is not installed: run scripts/setup.sh";
    const bool have_assimp = testing::run_command("command -v assimp").status == 0;
    if (!have_assimp)
        FAIL() << "assimp (Debian's assimp-utils) is not installed: run scripts/setup.sh";
    int loaded = 0, refused = 0, compared = 0;
    for (const auto& e : fs::directory_iterator(kModels)) {
        if (e.path().extension() != ".obj") continue;
        const std::string name = e.path().filename().string();
        const auto r = testing::run_command(std::string(CLSHADE_BINARY) + " info '" +
                                            e.path().string() + "' --json");
        ASSERT_TRUE(r.status == 0 || r.status == 2) << name << ": exit " << r.status << "\n"
                                                    << r.err;
        if (r.status == 2) {
            ++refused;
            EXPECT_NE(r.err.find(name), std::string::npos) << name << ": " << r.err;
            EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
            EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << "one line: " << r.err;
            continue;
        }
        ++loaded;
        nlohmann::json j;
        ASSERT_NO_THROW(j = nlohmann::json::parse(r.out)) << name;
        if (kNotWellFormed.count(name)) continue;
        const auto a = testing::run_command("assimp info '" + e.path().string() + "' -tri 2>&1");
        std::smatch m;
        if (!std::regex_search(a.out, m, std::regex(R"(Faces:\s+(\d+))")))
            continue;  // assimp refused it
        // assimp counts points and lines (`p`, `l`) as faces too: compare triangle-only meshes.
        if (!std::regex_search(a.out, std::regex(R"(Primitive Types:\s+triangles\s*\n)"))) continue;
        EXPECT_EQ(j["triangles"].get<long>(), std::stol(m[1])) << name;
        ++compared;
    }
    EXPECT_GE(loaded, 15);
    EXPECT_GE(compared, 10);
    EXPECT_GE(refused, 1);  // box_UTF16BE.obj (UTF-16 is not an OBJ) and the point/line-only files
}

}  // namespace
}  // namespace clshade
