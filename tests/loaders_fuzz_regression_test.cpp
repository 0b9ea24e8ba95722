// clshade — inputs the fuzz targets (fuzz/, docs/reliability.md) found to break a reader, each
// reduced to its essence and kept here as a plain test, so the fix stays fixed without a fuzzer.
#include <cmath>

#include <gtest/gtest.h>

#include "common/errors.h"
#include "loaders/mtl_loader.h"
#include "loaders/obj_loader.h"
#include "loaders/scene_loader.h"
#include "loaders_test_util.h"

namespace clshade {
namespace {

using testing_loaders::input_error_of;
using testing_loaders::ScratchDir;

// mtl_fuzzer: `Ks 1e39` is a finite double but an infinite float, and parse_mtl returned a
// material with an infinite Ks (every later shading of it NaN). Now a clean error on its line.
TEST(FuzzRegression, MtlNumberBeyondFloatRangeIsAnError) {
    ScratchDir dir;
    for (const char* statement : {"Ks 1e39 0.9 0.9", "Kd 0.5 3.5e38 0.5", "Ns 1e39", "Ke 1e300"}) {
        const std::string path = dir.write("a.mtl", std::string("newmtl a\n") + statement + "\n");
        const std::string e = input_error_of([&] { parse_mtl(path); });
        EXPECT_NE(e.find(path + ": line 2: "), std::string::npos) << e;
        EXPECT_NE(e.find("beyond the float range"), std::string::npos) << e;
    }
    // The largest float itself is still a (finite) value.
    const std::string path = dir.write("b.mtl", "newmtl b\nKs 3.4e38\n");
    const MtlFile m = parse_mtl(path);
    ASSERT_EQ(m.materials.size(), 1u);
    EXPECT_TRUE(std::isfinite(m.materials[0].Ks.x));
}

// scene_fuzzer: an unknown key with a JSON escape for a control character ("ambi\nt") was named
// as it is, so the error message ran over two lines. Now such a key is shown quoted and escaped.
TEST(FuzzRegression, AnUnknownKeyWithAControlCharacterIsNamedOnOneLine) {
    ScratchDir dir;
    dir.write("m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    const std::string path =
        dir.write("s.json", R"({"meshes": [{"obj": "m.obj"}], "ambi\nt": 0.1, "x\u0001": 1})");
    const std::string e = input_error_of([&] { load_scene(path); });
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
    EXPECT_NE(e.find(R"("ambi\nt": unknown key)"), std::string::npos) << e;
    const std::string p2 = dir.write("t.json", R"({"meshes": [{"obj": "m.obj", "x\u0001": 1}]})");
    const std::string e2 = input_error_of([&] { load_scene(p2); });
    EXPECT_NE(e2.find(R"(meshes[0]."x\u0001": unknown key)"), std::string::npos) << e2;
}

// scene_fuzzer, stop 22's long run (4.2 M executions in): a string *value* with a JSON escape for
// a control character, `"type": "envg\nttrnt"`, was quoted into the message as it was, which
// then ran over two lines. Now every InputError's message escapes control characters, whatever
// the reader or the value.
TEST(FuzzRegression, AValueWithAControlCharacterIsQuotedOnOneLine) {
    ScratchDir dir;
    dir.write("m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    const std::string path = dir.write(
        "s.json", R"({"meshes": [{"obj": "m.obj"}], "lights": [{"type": "envg\nttrnt"}]})");
    const std::string e = input_error_of([&] { load_scene(path); });
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
    EXPECT_NE(e.find(R"(lights[0].type: unknown light type "envg\nttrnt")"), std::string::npos)
        << e;
    // Any reader's message, any control character: the escape, never the byte.
    const InputError direct("a\tb.obj", "line 3", std::string("bad \x01 value\r\n"));
    EXPECT_STREQ(direct.what(), R"(a\tb.obj: line 3: bad \u0001 value\r\n)");
    EXPECT_EQ(direct.file(), "a\tb.obj");  // the file itself is kept as given
}

// Found with the scene target's checks (fuzz/scene_fuzzer.cpp) on hand-written boundary inputs:
// a JSON number is read as a finite double, then stored as a float, so `1e39` became an
// infinite camera, ambient or light intensity. Now every number a scene (or a manifest) gives
// must be within the float range, and the error names its key path.
TEST(FuzzRegression, SceneNumberBeyondFloatRangeIsAnError) {
    ScratchDir dir;
    dir.write("m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    struct Case {
        const char* extra;
        const char* place;
    };
    for (const Case& c : {
             Case{R"("camera": {"position": [1e39, 0, 0], "look_at": [0, 0, 0]})",
                  "camera.position[0]"},
             Case{R"("ambient": 1e39)", "ambient"},
             Case{R"("background": [0, -3.5e38, 0])", "background[1]"},
             Case{R"("lights": [{"type": "point", "position": [0, 1, 0], "intensity": 1e39}])",
                  "lights[0].intensity"},
             Case{R"("meshes": [{"obj": "m.obj", "translate": [0, 0, 1e300]}])",
                  "meshes[0].translate[2]"},
         }) {
        std::string text = std::string("{") + c.extra;
        if (std::string(c.extra).find("\"meshes\"") == std::string::npos)
            text += R"(, "meshes": [{"obj": "m.obj"}])";
        const std::string path = dir.write("s.json", text + "}");
        try {
            load_scene(path);
            ADD_FAILURE() << "accepted: " << text;
        } catch (const InputError& e) {
            EXPECT_EQ(e.file(), path);
            EXPECT_EQ(e.place(), c.place) << e.what();
            EXPECT_NE(std::string(e.what()).find("within the float range"), std::string::npos)
                << e.what();
        }
    }
    // 3.4e38 itself is a float.
    const std::string path =
        dir.write("ok.json", R"({"ambient": 3.4e38, "meshes": [{"obj": "m.obj"}]})");
    EXPECT_TRUE(std::isfinite(load_scene(path).ambient.x));
}

}  // namespace
}  // namespace clshade
