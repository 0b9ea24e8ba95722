// clshade — libFuzzer target for the scene JSON reader (loaders/scene_loader.h);
// docs/reliability.md.
//
// Each input is a scene file (in.json in the scratch folder). Beside it lie the files a scene may
// name, written once at start-up: m.obj (one triangle, `mtllib m.mtl`, `usemtl red`), m.mtl and
// e.hdr (a 4 x 2 Radiance environment image), so that inputs naming them get past the file checks
// and through the mesh placement, the environment decoding, reduction and median cut. (The OBJ,
// MTL and image readers themselves are fuzzed by their own targets, not through this one.)
// Every input is loaded twice, without and with an AssetCache (fresh per input): asset_cache.h
// promises the same Scene, warnings and errors. A loaded Scene must hold loaders/scene.h's
// promises and a camera within SPEC §2's limits.
#include <cmath>
#include <string>

#include "fuzz/fuzz_util.h"
#include "fuzz/scene_checks.h"
#include "loaders/asset_cache.h"
#include "loaders/environment.h"
#include "loaders/lights/directional.h"
#include "loaders/lights/median_cut.h"
#include "loaders/lights/point.h"
#include "loaders/lights/spot.h"
#include "loaders/scene_loader.h"

using namespace clshade;
using namespace clshade::fuzz;

namespace {

std::string g_path;

// A Radiance RGBE image, W x H (W < 8: flat scanlines, no run-length encoding).
std::string tiny_hdr() {
    std::string s = "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 2 +X 4\n";
    const unsigned char texels[8][4] = {
        {128, 128, 128, 129}, {200, 100, 50, 128}, {10, 20, 30, 130}, {255, 255, 255, 127},
        {0, 0, 0, 0},         {64, 128, 255, 128}, {128, 0, 0, 131},  {90, 90, 200, 126}};
    for (const auto& t : texels) s.append(reinterpret_cast<const char*>(t), 4);
    return s;
}

std::string difference(const Scene& a, const Scene& b) {
    if (a.positions.size() != b.positions.size() || a.normals.size() != b.normals.size() ||
        a.triangles.size() != b.triangles.size())
        return "geometry sizes";
    for (size_t i = 0; i < a.positions.size(); ++i)
        if (!same_bits(a.positions[i], b.positions[i])) return "position " + std::to_string(i);
    for (size_t i = 0; i < a.normals.size(); ++i)
        if (!same_bits(a.normals[i], b.normals[i])) return "normal " + std::to_string(i);
    for (size_t i = 0; i < a.triangles.size(); ++i)
        if (!same_bits(a.triangles[i], b.triangles[i])) return "triangle " + std::to_string(i);
    if (a.materials.size() != b.materials.size()) return "material count";
    if (a.lights.size() != b.lights.size()) return "light count";
    if (!same_bits(a.camera.position, b.camera.position) ||
        !same_bits(a.camera.look_at, b.camera.look_at) || a.camera.width != b.camera.width ||
        a.camera.height != b.camera.height || !same_bits(a.camera.fov_y_deg, b.camera.fov_y_deg))
        return "camera";
    for (size_t i = 0; i < a.lights.size(); ++i) {
        const EnvironmentLight *x = a.lights[i].as<EnvironmentLight>(),
                               *y = b.lights[i].as<EnvironmentLight>();
        if (!x != !y) return "light " + std::to_string(i) + " type";
        if (!x) continue;
        if (!x->map != !y->map) return "light " + std::to_string(i) + " map";
        if (x->map && (x->map->width != y->map->width || x->map->height != y->map->height ||
                       x->map->rgb != y->map->rgb))
            return "light " + std::to_string(i) + " map texels";
        if (!x->median_cut != !y->median_cut ||
            (x->median_cut && x->median_cut->size() != y->median_cut->size()))
            return "light " + std::to_string(i) + " median cut";
    }
    if (a.warnings != b.warnings) return "warnings";
    return "";
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    ::setenv("CLSHADE_LOAD_THREADS", "1", 1);
    write_file("m.mtl", "newmtl red\nKd 0.8 0.1 0.1\nKs 0.5 0.5 0.5\nNs 32\n");
    write_file("m.obj",
               "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nusemtl red\n"
               "f 1//1 2//1 3//1\n");
    write_file("e.hdr", tiny_hdr());
    g_path = scratch_dir() + "/in.json";
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (names_another_scratch(data, size)) return 0;  // fuzz_util.h
    write_file("in.json", data, size);
    Scene plain, cached;
    const Outcome a = expect_clean("load_scene", [&] { plain = load_scene(g_path); });
    const Outcome b = expect_clean("load_scene (cached)", [&] {
        AssetCache cache;
        cached = load_scene(g_path, {}, &cache);
    });
    check(a.ok == b.ok && a.error == b.error,
          "load_scene says \"" + (a.ok ? std::string("ok") : a.error) + "\", with a cache \"" +
              (b.ok ? std::string("ok") : b.error) + "\"");
    if (!a.ok) return 0;
    const std::string d = difference(plain, cached);
    check(d.empty(), "load_scene with and without a cache differ at " + d);
    check_scene(plain, "load_scene");
    check(!plain.triangles.empty(), "load_scene: a scene without triangles");
    const Camera& c = plain.camera;
    check(c.width >= 1 && c.width <= 16384 && c.height >= 1 && c.height <= 16384 &&
              static_cast<long long>(c.width) * c.height <= 64LL * 1024 * 1024,
          "load_scene: image size outside SPEC §2's limits");
    check(finite(c.position) && finite(c.look_at) && finite(c.up) && c.position != c.look_at,
          "load_scene: a camera with non-finite or coincident points");
    check(c.fov_y_deg > 0 && c.fov_y_deg < 180, "load_scene: fov_y_deg outside (0, 180)");
    for (const Light& l : plain.lights) {
        bool ok = true;
        if (const PointLight* p = l.as<PointLight>())
            ok = finite(p->position) && finite(p->intensity) && std::isfinite(p->range);
        else if (const SpotLight* s = l.as<SpotLight>())
            ok = finite(s->position) && finite(s->direction) && finite(s->intensity) &&
                 std::isfinite(s->range) && std::isfinite(s->falloff_start_deg);
        else if (const DirectionalLight* d = l.as<DirectionalLight>())
            ok = finite(d->direction) && finite(d->radiance);
        else if (const EnvironmentLight* e = l.as<EnvironmentLight>())
            ok = std::isfinite(e->scale) && std::isfinite(e->rotation_deg);
        check(ok, "load_scene: a light with a non-finite value");
    }
    check(finite(plain.ambient) && non_negative(plain.ambient) && finite(plain.background) &&
              non_negative(plain.background),
          "load_scene: a negative or non-finite ambient or background");
    return 0;
}
