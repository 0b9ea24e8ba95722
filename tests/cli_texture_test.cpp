// The command line's side of issue 14: `--aov` writes the `uv.U uv.V` channels, a missing texture
// is a warning naming the MTL line, and `--strict` makes it exit 2 with nothing written.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>

#include "tests/support/process.h"

namespace clshade {
namespace {

using testing::run_command;
using testing::TempDir;

std::string q(const std::string& s) { return "'" + s + "'"; }
const std::string kBin = CLSHADE_BINARY;

void write_scene(const TempDir& dir, const std::string& map_line) {
    dir.write("m.mtl", "newmtl a\nKd 1 1 1\n" + map_line + "\n");
    dir.write("m.obj",
              "mtllib m.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n"
              "vt 0 0\nvt 2 0\nvt 2 3\nvt 0 3\nusemtl a\nf 1/1 2/2 3/3 4/4\n");
    dir.write("s.json",
              "{\"camera\": {\"position\": [0, 0, 3], \"look_at\": [0, 0, 0], \"width\": 32, "
              "\"height\": 24}, \"meshes\": [{\"obj\": \"m.obj\"}], \"lights\": "
              "[{\"type\": \"directional\", \"direction\": [0, 0, -1], \"radiance\": 1}]}");
}

TEST(CliTexture, AovHoldsTheTextureCoordinates) {
    TempDir dir;
    write_scene(dir, "");
    const auto r = run_command(kBin + " render " + q(dir.file("s.json")) + " -o " +
                               q(dir.file("o.exr")) + " --aov");
    ASSERT_EQ(r.status, 0) << r.err;
    auto in = OIIO::ImageInput::open(dir.file("o.exr"));
    ASSERT_TRUE(in);
    const OIIO::ImageSpec& spec = in->spec();
    const int u = spec.channelindex("uv.U"), v = spec.channelindex("uv.V");
    ASSERT_GE(u, 0);
    ASSERT_GE(v, 0);
    std::vector<float> px(size_t(spec.width) * spec.height * spec.nchannels);
    ASSERT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data()));
    // The quad fills the middle; its uv runs (0, 0) at the bottom left to (2, 3) at the top right.
    auto at = [&](int x, int y, int c) {
        return px[(size_t(y) * spec.width + x) * spec.nchannels + c];
    };
    EXPECT_LT(at(10, 12, u), at(20, 12, u));
    EXPECT_GT(at(16, 8, v), at(16, 16, v));
    EXPECT_GT(at(16, 8, v), 1.0f);
    EXPECT_EQ(at(0, 0, u), 0.0f);  // nothing hit
}

TEST(CliTexture, AMissingTextureWarnsAndStrictExitsTwoWritingNothing) {
    TempDir dir;
    write_scene(dir, "map_Kd missing.png");
    const auto r =
        run_command(kBin + " render " + q(dir.file("s.json")) + " -o " + q(dir.file("o.png")));
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.err.find("warning: " + dir.file("m.mtl") + ": line 3: texture file"),
              std::string::npos)
        << r.err;
    const auto s = run_command(kBin + " render " + q(dir.file("s.json")) + " -o " +
                               q(dir.file("strict.png")) + " --strict");
    EXPECT_EQ(s.status, 2) << s.err;
    EXPECT_NE(s.err.find(dir.file("m.mtl") + ": line 3: "), std::string::npos) << s.err;
    EXPECT_FALSE(testing::file_exists(dir.file("strict.png")));
    const auto i = run_command(kBin + " info " + q(dir.file("s.json")) + " --strict");
    EXPECT_EQ(i.status, 2) << i.err;
}

}  // namespace
}  // namespace clshade
