// The frame pipeline (host/app/pipeline.h) and the banded shader (host/gpu/shader.h): bands of
// any size give the same bits, the scene is uploaded once per scene, files written band by band
// equal files written whole, and validate checks an approximation twice (SPEC §6).
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "host/app/pipeline.h"
#include "host/raster/raster.h"
#include "host/raster/shadow_maps.h"
#include "host/validate/approximations.h"
#include "loaders/environment.h"
#include "loaders/image_io.h"
#include "loaders/lights/median_cut.h"
#include "loaders/scene_loader.h"
#include "tests/support/kernel_fixture.h"
#include "tests/support/process.h"

namespace clshade {
namespace {

const std::string kExamples = std::string(CLSHADE_SOURCE_DIR) + "/examples/";

Scene example(const std::string& name, int w, int h) {
    SceneLoadOptions o;
    o.width = w;
    o.height = h;
    return load_scene(kExamples + name, o);
}

void expect_same_bits(const ShadedImage& a, const ShadedImage& b, const std::string& what) {
    ASSERT_EQ(a.width, b.width);
    ASSERT_EQ(a.height, b.height);
    EXPECT_TRUE(a.rgb == b.rgb) << what << ": rgb";
    EXPECT_TRUE(a.covered == b.covered) << what << ": coverage";
    EXPECT_TRUE(a.P == b.P && a.N == b.N && a.Ka == b.Ka && a.Kd == b.Kd && a.Ks == b.Ks &&
                a.Ns == b.Ns && a.primid == b.primid)
        << what << ": AOVs";
}

TEST(FrameBands, AnyBandSizeGivesTheSameBits) {
    // A visible environment (its background lookup uses the band's row offset), smooth and flat
    // faces, and a frame whose height is not a multiple of the band.
    const Scene scene = example("env_sunset_median_cut.json", 97, 61);
    const VisibilityBuffer vis = rasterize(scene);
    KernelShader whole(testing::test_runtime());
    const ShadedImage ref = whole.shade(scene, vis, true);
    ASSERT_EQ(whole.band_pixels(), size_t(1) << 18);
    for (size_t band : {size_t(1), size_t(97 * 2), size_t(97 * 7 + 5), size_t(97 * 60)}) {
        ShaderLayout layout;
        layout.band_pixels = band;
        KernelShader banded(testing::test_runtime(), layout);
        expect_same_bits(banded.shade(scene, vis, true), ref, "band " + std::to_string(band));
    }
}

// Bands handed to the sink one by one (copied into its image) and bands written in place into
// an ImageAccumulator's frame (ImageSink::band_in_place) are the same bits: background, visible
// environment, culled rows padded to whole work-items, any band size.
class CopyingSink : public ImageSink {
public:
    CopyingSink(int w, int h) { image.allocate(w, h, false); }
    void write_band(int y0, const ShadedImage& band) override {
        image.paste(y0, band);
        ++bands;
    }
    ShadedImage image;
    size_t bands = 0;
};

class CountingAccumulator : public ImageAccumulator {
public:
    using ImageAccumulator::ImageAccumulator;
    void write_band(int y0, const ShadedImage& band) override {
        ImageAccumulator::write_band(y0, band);
        ++bands;
    }
    size_t bands = 0;
};

TEST(FrameBands, BandsWrittenInPlaceEqualBandsHandedToTheSink) {
    for (const char* name :
         {"env_sunset_median_cut.json", "showroom.json", "many_lights_1k.json"}) {
        const Scene scene = example(name, 97, 61);
        const VisibilityBuffer vis = rasterize(scene);
        for (size_t band : {size_t(97), size_t(97 * 7 + 5), size_t(97 * 61)}) {
            ShaderLayout layout;
            layout.band_pixels = band;
            KernelShader sh(testing::test_runtime(), layout);
            DeviceScene device(testing::test_runtime(), scene);
            const DeviceLights shadowed = [&] {
                if (!scene_has_shadows(scene)) return DeviceLights{};
                const ShadowMaps maps = build_shadow_maps(scene);
                return upload_lights(testing::test_runtime(), pack_lights(scene, &maps));
            }();
            const DeviceLights& lights = scene_has_shadows(scene) ? shadowed : device.lights;
            CopyingSink copied(97, 61);
            const FrameStats a = sh.shade_frame(scene, device, lights, vis, false, copied);
            CountingAccumulator in_place(97, 61, false);
            const FrameStats b = sh.shade_frame(scene, device, lights, vis, false, in_place);
            const std::string what = std::string(name) + ", band " + std::to_string(band);
            EXPECT_EQ(copied.bands, a.bands) << what;
            EXPECT_EQ(in_place.bands, 0u) << what << ": the accumulator's bands were copied";
            EXPECT_EQ(a.culled, b.culled) << what;
            EXPECT_EQ(a.points, b.points) << what;
            expect_same_bits(in_place.image, copied.image, what);
            if (std::string(name) == "many_lights_1k.json") {
                EXPECT_TRUE(a.culled) << what;
            }
        }
    }
    // With AOV planes the accumulator's frame is not handed out (they would stay unwritten).
    ImageAccumulator aov(8, 4, true);
    EXPECT_EQ(aov.band_in_place(0, 4).rgb, nullptr);
    ImageAccumulator plain(8, 4, false);
    EXPECT_EQ(plain.band_in_place(1, 3).rgb, plain.image.rgb.data() + 8 * 3);
    EXPECT_EQ(plain.band_in_place(1, 3).covered, plain.image.covered.data() + 8);
    EXPECT_EQ(plain.band_in_place(2, 3).rgb, nullptr) << "rows past the frame";
}

TEST(FrameBands, StatsCountBandsAndPoints) {
    const Scene scene = example("lecture_spheres.json", 64, 40);
    const VisibilityBuffer vis = rasterize(scene);
    ShaderLayout layout;
    layout.band_pixels = 64 * 16;  // 16 rows a band: 3 bands for 40 rows
    KernelShader sh(testing::test_runtime(), layout);
    DeviceScene device(testing::test_runtime(), scene);
    ImageAccumulator acc(64, 40, false);
    const FrameStats st = sh.shade_frame(scene, device, device.lights, vis, false, acc);
    EXPECT_EQ(st.bands, 3u);
    size_t covered = 0;
    for (std::uint32_t p : vis.prim) covered += p != VisibilityBuffer::kMiss;
    EXPECT_EQ(st.points, covered);
    EXPECT_GE(st.total_ms, st.resolve_ms + st.shade_ms);
}

TEST(FramePipeline, UploadsASceneOnceAndReplacesItForAnother) {
    FramePipeline p;
    const Scene a = example("lecture_spheres.json", 32, 24);
    const Scene b = example("showroom.json", 32, 24);
    p.device_scene(a);
    p.device_scene(a);
    EXPECT_EQ(p.scene_uploads(), 1u) << "the same scene is not uploaded again";
    Scene moved = a;  // a camera-path frame: a copy of the scene with another camera
    moved.camera.position.x += 1;
    p.device_scene(moved, &a);
    EXPECT_EQ(p.scene_uploads(), 1u) << "frames keyed by their base scene share it";
    const DeviceScene& other = p.device_scene(b);
    EXPECT_EQ(p.scene_uploads(), 2u);
    EXPECT_EQ(other.lights.spot_count, 1u);  // showroom's spot light: b's lights, not a's
    EXPECT_EQ(p.device_scene(a).lights.spot_count, 0u);
    EXPECT_EQ(p.scene_uploads(), 3u);
}

TEST(FramePipeline, StreamedFileEqualsTheWholeImageWritten) {
    testing::TempDir dir;
    const Scene scene = example("showroom.json", 120, 70);
    const VisibilityBuffer vis = rasterize(scene);
    ShaderLayout layout;
    layout.band_pixels = 120 * 9;  // 8 bands
    FramePipeline p(-1, layout);
    for (bool aov : {false, true})
        for (const char* ext : {".exr", ".png"}) {
            if (aov && std::string(ext) == ".png") continue;
            WriteOptions wo;
            wo.aov = aov;
            const std::string streamed = dir.file(std::string("s") + (aov ? "a" : "") + ext);
            const std::string whole = dir.file(std::string("w") + (aov ? "a" : "") + ext);
            const FrameStats st = p.render(scene, vis, streamed, wo);
            EXPECT_EQ(st.bands, 8u);
            write_image(whole, p.shader().shade(scene, vis, aov), wo);
            EXPECT_TRUE(testing::read_file(streamed) == testing::read_file(whole)) << ext << aov;
        }
    for (const auto& e : std::filesystem::directory_iterator(dir.path()))
        EXPECT_EQ(e.path().filename().string().find("clshade-tmp"), std::string::npos)
            << "temporary left behind: " << e.path();
}

TEST(FramePipeline, ValidatePassesMedianCutAgainstTheReferencesOwnMedianCut) {
    // SPEC §6: the kernel against the reference evaluating the same approximation, and the
    // approximation against the exact model reported on its own.
    const Scene scene = example("env_sunset_median_cut.json", 80, 45);
    const auto* env = scene.lights[0].as<EnvironmentLight>();
    ASSERT_TRUE(env && env->median_cut);
    EXPECT_EQ(env->median_cut->size(), 256u);
    const VisibilityBuffer vis = rasterize(scene);
    FramePipeline p;
    const Validation v = p.validate(scene, vis, {});
    EXPECT_TRUE(v.metrics.pass) << v.json.dump(2);
    EXPECT_LE(v.metrics.max_rel_err, 1e-3);
    ASSERT_TRUE(v.json.contains("approximations")) << v.json.dump(2);
    const nlohmann::json& a = v.json["approximations"]["environment"];
    EXPECT_EQ(a["method"], "median-cut");
    EXPECT_EQ(a["pixels"], v.metrics.covered);
    // 256 lights are not 8192 texels: the approximation has an error of its own, far above the
    // kernel-vs-reference agreement and below median cut's known few percent (docs/environment.md).
    EXPECT_GT(a["mean_rel_err"].get<double>(), 10 * v.metrics.mean_rel_err);
    EXPECT_LT(a["mean_rel_err"].get<double>(), 0.1);
    EXPECT_GE(a["p99_rel_err"].get<double>(), a["mean_rel_err"].get<double>() * 0.5);

    // The reference's approximate image is the exact reference evaluated over the median-cut
    // lights instead of the texels: shading the exact scene against it must fail validation.
    const Scene exact = exact_scene(scene);
    const ValidationMetrics exact_vs_approx =
        compare_images(p.shader().shade(exact, vis), v.reference, 1e-3);
    EXPECT_FALSE(exact_vs_approx.pass) << "exact and median-cut references should differ";
}

TEST(FramePipeline, ExactSceneDropsEveryApproximation) {
    const Scene scene = example("env_sunset_median_cut.json", 16, 9);
    // The example's median-cut lights cast shadows (issue 13): two kinds.
    ASSERT_EQ(approximations_in(scene).size(), 2u);
    EXPECT_EQ(approximations_in(scene)[0].kind, "environment");
    EXPECT_EQ(approximations_in(scene)[0].method, "median-cut");
    EXPECT_EQ(approximations_in(scene)[1].kind, "shadows");
    EXPECT_EQ(approximations_in(scene)[1].method, "shadow-map");
    const Scene exact = exact_scene(scene);
    EXPECT_TRUE(approximations_in(exact).empty());
    EXPECT_EQ(exact.lights[0].as<EnvironmentLight>()->method, "exact");
    PackedLights packed = pack_lights(exact);
    size_t nonzero = 0;
    const EnvironmentMap& m = *exact.lights[0].as<EnvironmentLight>()->map;
    for (int j = 0; j < m.height; ++j)
        for (int i = 0; i < m.width; ++i) {
            const float* t = m.texel(i, j);
            nonzero += t[0] != 0 || t[1] != 0 || t[2] != 0;
        }
    EXPECT_EQ(packed.directional.size(), nonzero);           // one record a non-zero texel
    EXPECT_EQ(pack_lights(scene).directional.size(), 256u);  // one a median-cut light
}

}  // namespace
}  // namespace clshade
