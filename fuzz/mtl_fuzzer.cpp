// clshade — libFuzzer target for the MTL reader (loaders/mtl_loader.h); docs/reliability.md.
//
// Each input is an MTL library (in.mtl in the scratch folder). parse_mtl must return materials
// that keep mtl_loader.h's promises (finite, non-negative colours; d in [0, 1]; texture paths
// resolved against the library's folder) or throw a one-line InputError.
#include <string>

#include "fuzz/fuzz_util.h"
#include "fuzz/scene_checks.h"
#include "loaders/mtl_loader.h"

using namespace clshade;
using namespace clshade::fuzz;

namespace {
std::string g_path;
}

extern "C" int LLVMFuzzerInitialize(int*, char***) {
    g_path = scratch_dir() + "/in.mtl";
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (names_another_scratch(data, size)) return 0;  // fuzz_util.h
    write_file("in.mtl", data, size);
    MtlFile mtl;
    expect_clean("parse_mtl", [&] { mtl = parse_mtl(g_path); });
    for (const Material& m : mtl.materials) {
        check_material(m, "parse_mtl");
        for (const TextureMap* map :
             {&m.map_Ka, &m.map_Kd, &m.map_Ks, &m.map_Ns, &m.map_d, &m.map_bump, &m.map_norm})
            check(map->path.empty() || map->path.front() == '/',
                  "parse_mtl: a texture path not resolved to the library's folder: " + map->path);
    }
    return 0;
}
