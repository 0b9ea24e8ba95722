// The command line end to end (SPEC §4, §5): the built binary run as a user would.
#include <gtest/gtest.h>

#include <OpenImageIO/imageio.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>

#include "tests/support/process.h"

namespace clshade {
namespace {

using testing::file_exists;
using testing::read_file;
using testing::run_command;
using testing::TempDir;

const std::string kBin = CLSHADE_BINARY;
const std::string kExamples = std::string(CLSHADE_SOURCE_DIR) + "/examples";

std::string q(const std::string& s) { return "'" + s + "'"; }

testing::ProcessResult clshade(const std::string& args) { return run_command(kBin + " " + args); }

size_t line_count(const std::string& s) { return std::count(s.begin(), s.end(), '\n'); }

// A small scene of one quad and one light in `dir`, 64×48, with `extra` JSON members.
std::string write_small_scene(const TempDir& dir, const std::string& extra = "") {
    dir.write("quad.obj",
              "v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvn 0 0 1\nf 1//1 2//1 3//1 4//1\n");
    return dir.write("scene.json", R"({
  "camera": {"position": [0, 0, 3], "look_at": [0, 0, 0], "fov_y_deg": 50, "width": 64, "height": 48},
  "meshes": [{"obj": "quad.obj"}],
  "lights": [{"type": "point", "position": [0.5, 0.5, 2], "intensity": 5}])" +
                                       extra + "\n}\n");
}

TEST(Cli, RenderWritesPngAndPrintsASummary) {
    TempDir dir;
    std::string scene = write_small_scene(dir);
    auto r = clshade("render " + q(scene) + " -o " + q(dir.file("out.png")));
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(file_exists(dir.file("out.png")));
    EXPECT_NE(r.out.find("2 triangles"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("1 lights"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("64x48"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("raster"), std::string::npos);
    EXPECT_NE(r.out.find("shade"), std::string::npos);
    EXPECT_EQ(line_count(r.out), 1u);
}

TEST(Cli, ExrWithAovsHasEverySpecChannel) {
    TempDir dir;
    std::string scene = write_small_scene(dir);
    auto r = clshade("render " + q(scene) + " -o " + q(dir.file("out.exr")) + " --aov");
    ASSERT_EQ(r.status, 0) << r.err;
    auto in = OIIO::ImageInput::open(dir.file("out.exr"));
    ASSERT_TRUE(in);
    const auto& names = in->spec().channelnames;
    for (const char* want :
         {"R",    "G",    "B",    "A",    "P.X",  "P.Y",  "P.Z",  "N.X",  "N.Y", "N.Z",   "Ka.R",
          "Ka.G", "Ka.B", "Kd.R", "Kd.G", "Kd.B", "Ks.R", "Ks.G", "Ks.B", "Ns",  "primid"})
        EXPECT_NE(std::find(names.begin(), names.end(), want), names.end()) << want;
    // The centre pixel sees the quad (z = 0, normal +Z, default material Kd 0.8); a corner does
    // not.
    std::vector<float> px(in->spec().width * in->spec().height * in->spec().nchannels);
    ASSERT_TRUE(in->read_image(0, 0, 0, in->spec().nchannels, OIIO::TypeDesc::FLOAT, px.data()));
    auto channel = [&](int x, int y, const std::string& n) {
        int c = static_cast<int>(std::find(names.begin(), names.end(), n) - names.begin());
        return px[(static_cast<size_t>(y) * in->spec().width + x) * in->spec().nchannels + c];
    };
    EXPECT_FLOAT_EQ(channel(32, 24, "A"), 1.0f);
    EXPECT_NEAR(channel(32, 24, "P.Z"), 0.0f, 1e-5f);
    EXPECT_NEAR(channel(32, 24, "N.Z"), 1.0f, 1e-5f);
    EXPECT_NEAR(channel(32, 24, "Kd.G"), 0.8f, 1e-6f);
    EXPECT_GE(channel(32, 24, "primid"), 0.0f);
    EXPECT_FLOAT_EQ(channel(0, 0, "A"), 0.0f);
    EXPECT_FLOAT_EQ(channel(0, 0, "primid"), -1.0f);
}

TEST(Cli, RendersAreBitIdentical) {
    TempDir dir;
    const std::string scene = kExamples + "/showroom.json";
    for (const char* ext : {"png", "exr"}) {
        std::string a = dir.file(std::string("a.") + ext), b = dir.file(std::string("b.") + ext);
        ASSERT_EQ(clshade("render " + q(scene) + " --width 320 --height 180 -o " + q(a)).status, 0);
        ASSERT_EQ(clshade("render " + q(scene) + " --width 320 --height 180 -o " + q(b)).status, 0);
        EXPECT_TRUE(read_file(a) == read_file(b)) << ext << " renders differ";
        EXPECT_GT(read_file(a).size(), 1000u);
    }
}

TEST(Cli, ExposureBrightensPng) {
    TempDir dir;
    std::string scene = write_small_scene(dir);
    ASSERT_EQ(clshade("render " + q(scene) + " -o " + q(dir.file("a.png"))).status, 0);
    ASSERT_EQ(clshade("render " + q(scene) + " --exposure 1 -o " + q(dir.file("b.png"))).status, 0);
    auto mean = [](const std::string& path) {
        auto in = OIIO::ImageInput::open(path);
        std::vector<unsigned char> px(in->spec().image_pixels() * in->spec().nchannels);
        in->read_image(0, 0, 0, in->spec().nchannels, OIIO::TypeDesc::UINT8, px.data());
        double s = 0;
        for (unsigned char v : px) s += v;
        return s / px.size();
    };
    EXPECT_GT(mean(dir.file("b.png")), mean(dir.file("a.png")) + 5);
}

TEST(Cli, BareObjRendersWithDefaultsAndSaysSo) {
    TempDir dir;
    write_small_scene(dir);
    auto r = clshade("render " + q(dir.file("quad.obj")) + " -o " + q(dir.file("out.png")));
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_TRUE(file_exists(dir.file("out.png")));
    EXPECT_NE(r.err.find("default camera"), std::string::npos) << r.err;
}

std::vector<std::string> example_scenes() {
    std::vector<std::string> scenes;
    for (const auto& entry : std::filesystem::directory_iterator(kExamples))
        if (entry.path().extension() == ".json") scenes.push_back(entry.path().string());
    std::sort(scenes.begin(), scenes.end());
    return scenes;
}

TEST(Cli, ExamplesFolderHoldsTheShippedScenes) {
    std::vector<std::string> scenes = example_scenes();
    for (const char* name : {"lecture_spheres.json", "lecture_spheres_phong.json", "showroom.json"})
        EXPECT_NE(std::find(scenes.begin(), scenes.end(), kExamples + "/" + name), scenes.end())
            << name;
}

class CliExample : public ::testing::TestWithParam<std::string> {};

TEST_P(CliExample, ValidatePasses) {
    // The many-light examples at 96×54: the reference loops over up to 100,000 lights a pixel
    // (LightCullingExamples.* validates them through the library at small sizes too). The area
    // room at 160×100: approximations.area's exact quadrature over its floor and table took
    // ~1 min at its own 640×400.
    const bool many = GetParam().find("/many_lights_") != std::string::npos;
    const bool room = GetParam().find("/area_room.json") != std::string::npos;
    auto r = clshade("validate " + q(GetParam()) +
                     (many   ? " --width 96 --height 54"
                      : room ? " --width 160 --height 100"
                             : "") +
                     " --json");
    ASSERT_EQ(r.status, 0) << GetParam() << "\n" << r.out << r.err;
    nlohmann::json j = nlohmann::json::parse(r.out);
    for (const char* key : {"pixels", "covered", "max_rel_err", "mean_rel_err", "max_abs_err",
                            "rmse", "psnr_db", "failing_pixels", "worst_pixel", "pass"})
        EXPECT_TRUE(j.contains(key)) << key;
    EXPECT_TRUE(j["pass"].get<bool>());
    EXPECT_LE(j["max_rel_err"].get<double>(), 1e-3);
    EXPECT_GT(j["covered"].get<long>(), 0);
}

INSTANTIATE_TEST_SUITE_P(Examples, CliExample, ::testing::ValuesIn(example_scenes()),
                         [](const auto& param_info) {
                             return std::filesystem::path(param_info.param).stem().string();
                         });

TEST(Cli, ValidateFailsWithExitOneBeyondTolerance) {
    // Float kernels cannot match double precision to 1e-12: the failure path must report it.
    TempDir dir;
    std::string scene = write_small_scene(dir);
    auto r = clshade("validate " + q(scene) + " --json --rel-tol 1e-12");
    EXPECT_EQ(r.status, 1) << r.err;
    nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_FALSE(j["pass"].get<bool>());
    EXPECT_GT(j["failing_pixels"].get<long>(), 0);
}

TEST(Cli, ValidateReportWritesImagesAndHeatmap) {
    TempDir dir;
    std::string scene = write_small_scene(dir);
    auto r = clshade("validate " + q(scene) + " --report " + q(dir.file("report")));
    ASSERT_EQ(r.status, 0) << r.err;
    for (const char* f :
         {"kernel.exr", "kernel.png", "reference.exr", "reference.png", "error_heatmap.png"})
        EXPECT_TRUE(file_exists(dir.file(std::string("report/") + f))) << f;
}

TEST(Cli, InfoReportsTheScene) {
    auto r = clshade("info " + q(kExamples + "/showroom.json") + " --json");
    ASSERT_EQ(r.status, 0) << r.err;
    nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_GT(j["triangles"].get<long>(), 1000);
    EXPECT_EQ(j["meshes"].get<int>(), 1);
    EXPECT_EQ(j["lights"].get<int>(), 3);
    EXPECT_EQ(j["materials"].get<int>(), 7);  // the default + six from showroom.mtl
    EXPECT_EQ(j["bounds"].size(), 2u);
    EXPECT_TRUE(j["warnings"].is_array());
}

TEST(Cli, DevicesListsPoclCpu) {
    auto r = clshade("devices");
    ASSERT_EQ(r.status, 0) << r.err;
    EXPECT_NE(r.out.find("[0]"), std::string::npos);
    EXPECT_NE(r.out.find("CPU"), std::string::npos);
}

TEST(Cli, EveryCommandHasHelp) {
    for (const char* cmd : {"", "devices", "render", "info", "validate"}) {
        auto r = clshade(std::string(cmd) + " --help");
        EXPECT_EQ(r.status, 0) << cmd;
        EXPECT_NE(r.out.find("Usage"), std::string::npos) << cmd;
    }
}

// --- bad input: exit 2, one line on stderr naming the file and the place, no output -----------

struct BadCase {
    const char* name;
    const char* file;  // written into the temp dir ("" = none)
    const char* content;
    const char* args;    // after `clshade`, with {dir} replaced
    const char* expect;  // a substring the error line must hold
};

class CliBadInput : public ::testing::TestWithParam<BadCase> {};

TEST_P(CliBadInput, ExitsTwoWithOneClearLineAndNoOutput) {
    const BadCase& c = GetParam();
    TempDir dir;
    write_small_scene(dir);
    if (*c.file) dir.write(c.file, c.content);
    std::string args = c.args;
    for (size_t at; (at = args.find("{dir}")) != std::string::npos;)
        args.replace(at, 5, dir.path());
    auto r = clshade(args);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_EQ(line_count(r.err), 1u) << r.err;
    EXPECT_NE(r.err.find(c.expect), std::string::npos) << "stderr: " << r.err;
    EXPECT_FALSE(file_exists(dir.file("out.png")));
    EXPECT_FALSE(file_exists(dir.file("out.exr")));
}

const BadCase kBadCases[] = {
    {"NotJson", "s.json", "{\"camera\": {", "render {dir}/s.json -o {dir}/out.png", "s.json: line"},
    {"UnknownKey", "s.json",
     R"({"meshes": [{"obj": "quad.obj"}], "lights": [{"type": "point", "position": [0,0,1], "intensity": 1, "raduis": 2}]})",
     "render {dir}/s.json -o {dir}/out.png", "lights[0].raduis"},
    {"WrongType", "s.json",
     R"({"camera": {"position": [0,0,3], "look_at": [0,0,0], "fov_y_deg": "wide"}, "meshes": [{"obj": "quad.obj"}]})",
     "render {dir}/s.json -o {dir}/out.png", "camera.fov_y_deg"},
    {"WidthOutOfRange", "s.json",
     R"({"camera": {"position": [0,0,3], "look_at": [0,0,0], "width": 20000}, "meshes": [{"obj": "quad.obj"}]})",
     "render {dir}/s.json -o {dir}/out.png", "camera.width"},
    {"TooManyPixels", "s.json",
     R"({"camera": {"position": [0,0,3], "look_at": [0,0,0], "width": 16384, "height": 16384}, "meshes": [{"obj": "quad.obj"}]})",
     "render {dir}/s.json -o {dir}/out.png", "camera"},
    {"FovOutOfRange", "s.json",
     R"({"camera": {"position": [0,0,3], "look_at": [0,0,0], "fov_y_deg": 180}, "meshes": [{"obj": "quad.obj"}]})",
     "render {dir}/s.json -o {dir}/out.png", "camera.fov_y_deg"},
    {"HugeNumber", "s.json", R"({"camera": {"fov_y_deg": 1e999}, "meshes": [{"obj": "quad.obj"}]})",
     "render {dir}/s.json -o {dir}/out.png", "s.json"},
    {"NegativeIntensity", "s.json",
     R"({"meshes": [{"obj": "quad.obj"}], "lights": [{"type": "point", "position": [0,0,1], "intensity": -1}]})",
     "render {dir}/s.json -o {dir}/out.png", "lights[0].intensity"},
    {"ZeroDirection", "s.json",
     R"({"meshes": [{"obj": "quad.obj"}], "lights": [{"type": "directional", "direction": [0,0,0], "radiance": 1}]})",
     "render {dir}/s.json -o {dir}/out.png", "lights[0].direction"},
    {"FalloffWiderThanCone", "s.json",
     R"({"meshes": [{"obj": "quad.obj"}], "lights": [{"type": "spot", "position": [0,0,1], "direction": [0,0,-1], "intensity": 1, "total_width_deg": 20, "falloff_start_deg": 30}]})",
     "render {dir}/s.json -o {dir}/out.png", "lights[0]"},
    {"MissingObj", "s.json", R"({"meshes": [{"obj": "nowhere.obj"}]})",
     "render {dir}/s.json -o {dir}/out.png", "meshes[0].obj"},
    {"MissingScene", "", "", "render {dir}/absent.json -o {dir}/out.png", "absent.json"},
    {"ObjIndexOutOfRange", "m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n",
     "render {dir}/m.obj -o {dir}/out.png", "m.obj: line 4"},
    {"ObjIndexZero", "m.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n",
     "render {dir}/m.obj -o {dir}/out.png", "m.obj: line 4"},
    {"ObjNaNVertex", "m.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n",
     "render {dir}/m.obj -o {dir}/out.png", "m.obj: line 2"},
    {"ObjBinaryGarbage", "m.obj", "v 0 0 0\n\x01\x02\x03\xff\xfe garbage\n",
     "render {dir}/m.obj -o {dir}/out.png", "m.obj"},
    {"ObjEmpty", "m.obj", "", "render {dir}/m.obj -o {dir}/out.png", "m.obj"},
    {"UnsupportedOutput", "", "", "render {dir}/scene.json -o {dir}/out.bmp", "out.bmp"},
    {"OutputFolderMissing", "", "", "render {dir}/scene.json -o {dir}/no/such/out.png", "out.png"},
    {"AovNeedsExr", "", "", "render {dir}/scene.json -o {dir}/out.png --aov", "out.png"},
    {"MissingOutputOption", "", "", "render {dir}/scene.json", "--output"},
    {"UnknownCommand", "", "", "paint {dir}/scene.json", "paint"},
    {"DeviceOutOfRange", "", "", "render {dir}/scene.json -o {dir}/out.png --device 99",
     "--device 99"},
    {"BadWidthOverride", "", "", "render {dir}/scene.json -o {dir}/out.png --width 0", "width"},
    {"BadRelTol", "", "", "validate {dir}/scene.json --rel-tol -1", "--rel-tol"},
};

INSTANTIATE_TEST_SUITE_P(Cases, CliBadInput, ::testing::ValuesIn(kBadCases),
                         [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(Cli, NoOpenClDeviceIsAClearErrorWithExitTwo) {
    // An ICD loader pointed at an empty vendor folder sees no platform at all.
    TempDir dir;
    std::string scene = write_small_scene(dir);
    for (const std::string& args :
         {std::string("devices"), "render " + q(scene) + " -o " + q(dir.file("out.png"))}) {
        auto r = run_command("OCL_ICD_VENDORS=" + q(dir.path()) + " " + kBin + " " + args);
        EXPECT_EQ(r.status, 2) << args;
        EXPECT_NE(r.err.find("no OpenCL device"), std::string::npos) << r.err;
        EXPECT_EQ(line_count(r.err), 1u) << r.err;
    }
    EXPECT_FALSE(file_exists(dir.file("out.png")));
}

TEST(Cli, UnreadableObjPathIsBadInput) {
    TempDir dir;
    std::string folder = dir.file("folder.obj");
    ASSERT_EQ(run_command("mkdir " + q(folder)).status, 0);
    auto r = clshade("render " + q(folder) + " -o " + q(dir.file("out.png")));
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("folder.obj"), std::string::npos) << r.err;
    EXPECT_FALSE(file_exists(dir.file("out.png")));
}

TEST(Cli, FailedRenderLeavesAnExistingOutputUntouched) {
    TempDir dir;
    write_small_scene(dir);
    std::string out = dir.write("keep.png", "previous contents");
    dir.write("bad.json", "{\"meshes\": [{\"obj\": \"quad.obj\"}], \"bogus\": 1}");
    auto r = clshade("render " + q(dir.file("bad.json")) + " -o " + q(out));
    EXPECT_EQ(r.status, 2);
    EXPECT_EQ(read_file(out), "previous contents");
}

}  // namespace
}  // namespace clshade
