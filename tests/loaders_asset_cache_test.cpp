// clshade — the asset cache (loaders/asset_cache.h): files several scenes name are read once, and
// a scene loaded through the cache is the scene loaded without it, bit for bit.
#include <cstring>
#include <filesystem>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "env_test_util.h"
#include "loaders/asset_cache.h"
#include "loaders/environment.h"
#include "loaders/scene_loader.h"
#include "loaders_test_util.h"

namespace clshade {
namespace {

using ::testing::HasSubstr;
using testing_loaders::input_error_of;
using testing_loaders::ScratchDir;
namespace et = env_testing;
namespace fs = std::filesystem;

// A quad (ear-clipped into two triangles) with normals, a material from an MTL, and a statement
// that draws a warning. Coordinates with no short binary form, so rounding would show.
constexpr const char* kMesh =
    "mtllib m.mtl\n"
    "v 0.1 0.2 0.3\nv 1.7 0.11 -0.3\nv 1.3 1.9 0.7\nv -0.2 1.1 0.05\n"
    "vn 0.3 0.9 0.1\nvn -0.2 0.8 0.4\n"
    "l 1 2\n"
    "usemtl red\nf 1//1 2//2 3//1 4//2\n";
constexpr const char* kMtl = "newmtl red\nKd 0.9 0.1 0.2\nNs 20\nillum 7\n";

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

// The light's environment map; null for the other light types.
const EnvironmentMap* env_map(const Light& l) {
    const EnvironmentLight* e = l.as<EnvironmentLight>();
    return e ? e->map.get() : nullptr;
}

// Everything a loaded scene holds, compared exactly (floats by their bits).
void expect_same_scene(const Scene& a, const Scene& b) {
    EXPECT_TRUE(same_bits(a.positions, b.positions)) << "positions differ";
    EXPECT_TRUE(same_bits(a.normals, b.normals)) << "normals differ";
    ASSERT_EQ(a.triangles.size(), b.triangles.size());
    for (size_t t = 0; t < a.triangles.size(); ++t) {
        EXPECT_EQ(0, std::memcmp(&a.triangles[t], &b.triangles[t], sizeof(Triangle)))
            << "triangle " << t;
    }
    ASSERT_EQ(a.materials.size(), b.materials.size());
    for (size_t m = 0; m < a.materials.size(); ++m) {
        EXPECT_EQ(a.materials[m].name, b.materials[m].name);
        EXPECT_EQ(a.materials[m].Kd, b.materials[m].Kd);
        EXPECT_EQ(a.materials[m].Ns, b.materials[m].Ns);
        EXPECT_EQ(a.materials[m].illum, b.materials[m].illum);
    }
    EXPECT_EQ(a.warnings, b.warnings);
    EXPECT_EQ(a.mesh_count, b.mesh_count);
    EXPECT_EQ(a.bounds.min, b.bounds.min);
    EXPECT_EQ(a.bounds.max, b.bounds.max);
    ASSERT_EQ(a.lights.size(), b.lights.size());
    for (size_t l = 0; l < a.lights.size(); ++l) {
        ASSERT_EQ(bool(env_map(a.lights[l])), bool(env_map(b.lights[l])));
        if (!env_map(a.lights[l])) continue;
        EXPECT_EQ(env_map(a.lights[l])->width, env_map(b.lights[l])->width);
        EXPECT_EQ(env_map(a.lights[l])->height, env_map(b.lights[l])->height);
        EXPECT_TRUE(same_bits(env_map(a.lights[l])->rgb, env_map(b.lights[l])->rgb))
            << "light " << l;
    }
}

constexpr const char* kCamera = R"("camera": {"position": [0, 1, 5], "look_at": [0, 0.5, 0]})";

// Two scene files in different folders name models/mesh.obj (one of them twice), each with its
// own transforms, one of them mirroring.
struct TwoScenes {
    explicit TwoScenes(const ScratchDir& dir) {
        dir.write("models/mesh.obj", kMesh);
        dir.write("models/m.mtl", kMtl);
        a = dir.write("a.json", std::string("{") + kCamera + R"(, "meshes": [
            {"obj": "models/mesh.obj", "translate": [0.1, 0.2, 0.3], "rotate_deg": [10, 20, 30], "scale": 1.7},
            {"obj": "models/mesh.obj", "translate": [-2, 0, 0]}]})");
        b = dir.write("shots/b.json", std::string("{") + kCamera + R"(, "meshes": [
            {"obj": "../models/mesh.obj", "rotate_deg": [0, 45, 0], "scale": [1, -2, 0.5]}]})");
    }
    std::string a, b;
};

TEST(AssetCache, TwoScenesNamingOneObjParseItOnceAndMatchUncachedLoads) {
    ScratchDir dir;
    const TwoScenes scenes(dir);
    AssetCache cache;
    const Scene ca = load_scene(scenes.a, {}, &cache);
    const Scene cb = load_scene(scenes.b, {}, &cache);
    const AssetCache::Stats st = cache.stats();
    EXPECT_EQ(st.obj.loaded, 1u);
    EXPECT_EQ(st.obj.reused, 2u);  // a's second mesh and b's
    EXPECT_EQ(st.mtl.loaded, 1u);
    EXPECT_EQ(st.mtl.reused, 0u) << "an OBJ found in the cache does not read its MTL again";
    EXPECT_EQ(st.files_loaded(), 2u);
    EXPECT_EQ(st.files_reused(), 2u);

    const Scene ua = load_scene(scenes.a), ub = load_scene(scenes.b);
    expect_same_scene(ca, ua);
    expect_same_scene(cb, ub);
    // The transforms really differ, and the mirrored one is wound the other way.
    EXPECT_NE(ca.positions[0], cb.positions[0]);
    EXPECT_EQ(ca.triangles.size(), 4u);
    EXPECT_EQ(cb.triangles.size(), 2u);
    EXPECT_EQ(cb.materials[cb.triangles[0].material].name, "red");
    // The OBJ's warnings are said once per scene although a names the file twice.
    size_t unsupported = 0;
    for (const std::string& w : ca.warnings)
        unsupported += w.find("'l' statements") != std::string::npos;
    EXPECT_EQ(unsupported, 1u);
}

TEST(AssetCache, AnMtlSharedByTwoObjsIsReadOnce) {
    ScratchDir dir;
    dir.write("shared.mtl", "newmtl red\nKd 1 0 0\n");
    dir.write("one.obj", "mtllib shared.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl red\nf 1 2 3\n");
    dir.write("two.obj", "mtllib shared.mtl\nv 0 0 1\nv 1 0 1\nv 0 1 1\nusemtl red\nf 1 2 3\n");
    const std::string s =
        dir.write("s.json", std::string("{") + kCamera +
                                R"(, "meshes": [{"obj": "one.obj"}, {"obj": "two.obj"}]})");
    AssetCache cache;
    const Scene cached = load_scene(s, {}, &cache);
    EXPECT_EQ(cache.stats().obj.loaded, 2u);
    EXPECT_EQ(cache.stats().mtl.loaded, 1u);
    EXPECT_EQ(cache.stats().mtl.reused, 1u);
    expect_same_scene(cached, load_scene(s));
    ASSERT_EQ(cached.triangles.size(), 2u);
    EXPECT_EQ(cached.materials[cached.triangles[1].material].Kd, glm::vec3(1, 0, 0));
}

// Rewrites a file and moves its modification time on, so the change shows however coarse the
// file system's clock is.
void rewrite(const ScratchDir& dir, const std::string& relative, const std::string& content,
             int step_s) {
    const std::string p = dir.write(relative, content);
    fs::last_write_time(p, fs::last_write_time(p) + std::chrono::seconds(step_s));
}

TEST(AssetCache, AChangedObjOrMtlIsReadAgain) {
    ScratchDir dir;
    const TwoScenes scenes(dir);
    AssetCache cache;
    const Scene before = load_scene(scenes.b, {}, &cache);
    // Same size, one coordinate changed: only the stamp's time tells.
    std::string moved = kMesh;
    moved.replace(moved.find("v 0.1 0.2 0.3"), 13, "v 0.5 0.2 0.3");
    rewrite(dir, "models/mesh.obj", moved, 5);
    const Scene after = load_scene(scenes.b, {}, &cache);
    EXPECT_EQ(cache.stats().obj.loaded, 2u);
    EXPECT_EQ(cache.stats().obj.reused, 0u);
    EXPECT_FALSE(same_bits(after.positions, before.positions)) << "the old OBJ was used";
    expect_same_scene(after, load_scene(scenes.b));

    // Only the MTL changes: the OBJ that read it is parsed again.
    rewrite(dir, "models/m.mtl", "newmtl red\nKd 0.1 0.9 0.2\nNs 20\nillum 7\n", 10);
    const Scene recoloured = load_scene(scenes.b, {}, &cache);
    EXPECT_EQ(cache.stats().obj.loaded, 3u);
    EXPECT_EQ(recoloured.materials[recoloured.triangles[0].material].Kd,
              glm::vec3(0.1f, 0.9f, 0.2f));

    // Nothing changed: found.
    load_scene(scenes.b, {}, &cache);
    EXPECT_EQ(cache.stats().obj.loaded, 3u);
    EXPECT_EQ(cache.stats().obj.reused, 1u);
}

TEST(AssetCache, AMissingMtlThatAppearsIsRead) {
    ScratchDir dir;
    dir.write("m.obj", "mtllib late.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nusemtl blue\nf 1 2 3\n");
    const std::string s =
        dir.write("s.json", std::string("{") + kCamera + R"(, "meshes": [{"obj": "m.obj"}]})");
    AssetCache cache;
    const Scene without = load_scene(s, {}, &cache);
    EXPECT_EQ(without.triangles[0].material, 0u);
    dir.write("late.mtl", "newmtl blue\nKd 0 0 1\n");
    const Scene with = load_scene(s, {}, &cache);
    EXPECT_EQ(cache.stats().obj.loaded, 2u);
    EXPECT_EQ(with.materials[with.triangles[0].material].Kd, glm::vec3(0, 0, 1));
}

TEST(AssetCache, ACachedBadObjFailsEverySceneWithItsFileAndLine) {
    ScratchDir dir;
    dir.write("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
    const std::string a =
        dir.write("a.json", std::string("{") + kCamera + R"(, "meshes": [{"obj": "bad.obj"}]})");
    const std::string b = dir.write(
        "sub/b.json", std::string("{") + kCamera + R"(, "meshes": [{"obj": "../bad.obj"}]})");
    AssetCache cache;
    const std::string uncached = input_error_of([&] { load_scene(a); });
    EXPECT_THAT(uncached,
                HasSubstr(dir.path("bad.obj") + ": line 4: face vertex index 9 is out of range"));
    EXPECT_EQ(input_error_of([&] { load_scene(a, {}, &cache); }), uncached);
    EXPECT_EQ(input_error_of([&] { load_scene(b, {}, &cache); }), uncached);
    EXPECT_EQ(input_error_of([&] { load_scene(a, {}, &cache); }), uncached);
    EXPECT_EQ(cache.stats().obj.loaded, 1u);
    EXPECT_EQ(cache.stats().obj.reused, 2u);
}

std::string env_scene(const ScratchDir& dir, const std::string& name, const std::string& lights) {
    dir.write("tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    return dir.write(name, std::string("{") + kCamera +
                               R"(, "meshes": [{"obj": "tri.obj"}], "lights": [)" + lights + "]}");
}

TEST(AssetCache, EnvironmentImagesAreDecodedOnceAndReducedOncePerResolution) {
    ScratchDir dir;
    et::write_image(dir.path("sky.exr"), 16, 8, et::varied(16, 8));
    const std::string full =
        env_scene(dir, "full.json", R"({"type": "environment", "image": "sky.exr"})");
    const std::string small1 = env_scene(
        dir, "small1.json", R"({"type": "environment", "image": "sky.exr", "resolution": [4, 2]})");
    const std::string small2 =
        env_scene(dir, "small2.json", R"({"type": "point", "position": [0, 3, 0], "intensity": 1},
        {"type": "environment", "image": "sky.exr", "resolution": [4, 2], "scale": 2},
        {"type": "environment", "image": "sky.exr", "resolution": [8, 4]})");
    AssetCache cache;
    const Scene f = load_scene(full, {}, &cache), s1 = load_scene(small1, {}, &cache),
                s2 = load_scene(small2, {}, &cache);
    const AssetCache::Stats st = cache.stats();
    EXPECT_EQ(st.environment_image.loaded, 1u);
    EXPECT_EQ(st.environment_image.reused, 3u);
    EXPECT_EQ(st.environment_reduced.loaded, 2u);  // 4x2 and 8x4
    EXPECT_EQ(st.environment_reduced.reused, 1u);
    EXPECT_EQ(env_map(s1.lights[0]), env_map(s2.lights[1])) << "one 4x2 map, shared";
    EXPECT_EQ(env_map(s2.lights[2])->width, 8);
    expect_same_scene(f, load_scene(full));
    expect_same_scene(s1, load_scene(small1));
    expect_same_scene(s2, load_scene(small2));
}

TEST(AssetCache, ACachedBadImageNamesEachScenesFileAndLight) {
    ScratchDir dir;
    std::vector<float> rgb = et::uniform(8, 4, 1.0f);
    rgb[(1 * 8 + 2) * 3 + 1] = std::nanf("");
    et::write_image(dir.path("sky.exr"), 8, 4, rgb);
    const std::string a =
        env_scene(dir, "a.json", R"({"type": "environment", "image": "sky.exr"})");
    const std::string b =
        env_scene(dir, "b.json", R"({"type": "point", "position": [0, 3, 0], "intensity": 1},
        {"type": "environment", "image": "sky.exr"})");
    AssetCache cache;
    const std::string ea = input_error_of([&] { load_scene(a, {}, &cache); });
    const std::string eb = input_error_of([&] { load_scene(b, {}, &cache); });
    EXPECT_EQ(cache.stats().environment_image.loaded, 1u);
    EXPECT_EQ(cache.stats().environment_image.reused, 1u);
    EXPECT_THAT(ea, HasSubstr(a + ": lights[0].image: "));
    EXPECT_THAT(eb, HasSubstr(b + ": lights[1].image: "));
    EXPECT_THAT(eb, HasSubstr("texel (2, 1)"));
    EXPECT_EQ(ea, input_error_of([&] { load_scene(a); }));
    EXPECT_EQ(eb, input_error_of([&] { load_scene(b); }));
}

TEST(AssetCache, EntriesOverTheBudgetAreNotKept) {
    ScratchDir dir;
    const TwoScenes scenes(dir);
    AssetCache cache(1);  // one byte: nothing fits
    const Scene first = load_scene(scenes.b, {}, &cache);
    const Scene second = load_scene(scenes.b, {}, &cache);
    EXPECT_EQ(cache.stats().obj.loaded, 2u);
    EXPECT_EQ(cache.stats().obj.reused, 0u);
    EXPECT_GE(cache.stats().evicted, 2u);
    expect_same_scene(first, second);
}

TEST(AssetCache, ConcurrentLoadsOfOneFileReadItOnce) {
    ScratchDir dir;
    const TwoScenes scenes(dir);
    AssetCache cache;
    std::vector<Scene> loaded(4);
    std::vector<std::thread> threads;
    for (size_t i = 0; i < loaded.size(); ++i)
        threads.emplace_back(
            [&, i] { loaded[i] = load_scene(i % 2 ? scenes.a : scenes.b, {}, &cache); });
    for (std::thread& t : threads) t.join();
    EXPECT_EQ(cache.stats().obj.loaded, 1u);
    EXPECT_EQ(cache.stats().obj.reused, 5u);  // 2 meshes in each a, 1 in each b: 6 lookups
    EXPECT_EQ(cache.stats().mtl.loaded, 1u);
    const Scene ua = load_scene(scenes.a), ub = load_scene(scenes.b);
    for (size_t i = 0; i < loaded.size(); ++i) expect_same_scene(loaded[i], i % 2 ? ua : ub);
}

}  // namespace
}  // namespace clshade
