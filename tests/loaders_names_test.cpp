// Names are bytes (issue 10): a material name that is not UTF-8 (3ds Max writes Latin-1) is read
// as Latin-1 with one warning, so JSON and reports can show it; Blender's unnamed material
// (`newmtl ` / `usemtl `) loads. Small copies of assimp's test models in tests/data/names; the
// real ones from Debian's assimp-testmodels when installed.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include <nlohmann/json.hpp>
#include "common/text.h"

#include "loaders/scene_loader.h"
#include "tests/support/process.h"

namespace clshade {
namespace {

const std::string kData = std::string(CLSHADE_TEST_DATA) + "/names/";

TEST(Utf8, ValidAndInvalidSequences) {
    EXPECT_TRUE(is_valid_utf8(""));
    EXPECT_TRUE(is_valid_utf8("plain ascii"));
    EXPECT_TRUE(is_valid_utf8("Terraind\xc3\xa6k"));  // æ as UTF-8
    EXPECT_TRUE(is_valid_utf8("\xf0\x9f\x98\x80"));   // U+1F600
    EXPECT_FALSE(is_valid_utf8("Terraind\xe6k"));     // æ as Latin-1
    EXPECT_FALSE(is_valid_utf8("\xc0\xaf"));          // overlong '/'
    EXPECT_FALSE(is_valid_utf8("\xed\xa0\x80"));      // a surrogate
    EXPECT_FALSE(is_valid_utf8("\xf4\x90\x80\x80"));  // above U+10FFFF
    EXPECT_FALSE(is_valid_utf8("\xe2\x82"));          // truncated
    EXPECT_FALSE(is_valid_utf8("\x80"));              // a lone continuation byte
}

TEST(Utf8, Latin1MapsEveryByteToItsCodePoint) {
    EXPECT_EQ(latin1_to_utf8("Terraind\xe6k"), "Terraind\xc3\xa6k");
    std::string all;
    for (int c = 1; c < 256; ++c) all += static_cast<char>(c);
    const std::string u = latin1_to_utf8(all);
    EXPECT_TRUE(is_valid_utf8(u));
    EXPECT_EQ(u.size(), 127u + 2u * 128u);
    EXPECT_EQ(readable_utf8("caf\xc3\xa9"), "caf\xc3\xa9");  // valid UTF-8 is left alone
    EXPECT_EQ(readable_utf8("caf\xe9"), "caf\xc3\xa9");
}

TEST(LoaderNames, Latin1MaterialNameIsReadAsLatin1WithOneWarning) {
    const Scene s = load_scene(kData + "latin1.obj");
    ASSERT_EQ(s.materials.size(), 2u);
    EXPECT_EQ(s.materials[1].name, "Terraind\xc3\xa6k");
    EXPECT_EQ(s.triangles.at(0).material, 1u) << "the face still finds its material by its bytes";
    EXPECT_FLOAT_EQ(s.materials[1].Kd.y, 0.4f);
    int warnings = 0;
    for (const std::string& w : s.warnings) {
        EXPECT_TRUE(is_valid_utf8(w)) << w;
        warnings += w.find("not UTF-8") != std::string::npos;
    }
    EXPECT_EQ(warnings, 1);
}

TEST(LoaderNames, BlendersUnnamedMaterialLoads) {
    const Scene s = load_scene(kData + "empty_mat.obj");
    ASSERT_EQ(s.materials.size(), 2u);
    EXPECT_EQ(s.materials[1].name, "");
    EXPECT_FLOAT_EQ(s.materials[1].Kd.x, 0.5f);
    EXPECT_EQ(s.triangles.at(0).material, 1u) << "`usemtl ` selects the unnamed material";
    int warnings = 0;
    for (const std::string& w : s.warnings)
        warnings += w.find("newmtl without a name") != std::string::npos;
    EXPECT_EQ(warnings, 1);
}

TEST(LoaderNames, UnnamedUsemtlWithoutAnUnnamedMaterialTakesTheDefault) {
    const std::string dir = ::testing::TempDir();
    const std::string obj = dir + "/clshade_unnamed_usemtl.obj";
    {
        FILE* f = std::fopen(obj.c_str(), "w");
        ASSERT_TRUE(f);
        std::fputs("v 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl \nf 1 2 3\n", f);
        std::fclose(f);
    }
    const Scene s = load_scene(obj);
    EXPECT_EQ(s.triangles.at(0).material, 0u);
    int warnings = 0;
    for (const std::string& w : s.warnings)
        warnings += w.find("usemtl without a name") != std::string::npos;
    EXPECT_EQ(warnings, 1);
    std::remove(obj.c_str());
}

TEST(LoaderNames, AssimpTestModelsWithForeignNamesLoad) {
    const std::string dir = "/usr/share/assimp/models/OBJ/";
    if (!std::filesystem::exists(dir + "regr01.obj"))
        FAIL() << "Debian's assimp-testmodels is not installed: run scripts/setup.sh";
    for (const char* f : {"regr01.obj", "box_mat_with_spaces.obj", "empty_mat.obj"}) {
        const Scene s = load_scene(dir + f);
        EXPECT_GT(s.triangles.size(), 0u) << f;
        for (const Material& m : s.materials) EXPECT_TRUE(is_valid_utf8(m.name)) << f;
    }
}

TEST(LoaderNames, InfoJsonShowsAForeignNameInsteadOfFailing) {
    // Round 1: `clshade info regr01.obj --json` exited 3 (nlohmann's invalid-UTF-8 type_error).
    const auto r = testing::run_command(std::string(CLSHADE_BINARY) + " info '" + kData +
                                        "latin1.obj' --json");
    ASSERT_EQ(r.status, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["material_names"][1], "Terraind\xc3\xa6k");
}

}  // namespace
}  // namespace clshade
