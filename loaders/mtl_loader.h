// clshade — Wavefront MTL material libraries.
#pragma once

#include <string>
#include <vector>

#include "loaders/scene.h"

namespace clshade {

// Parses one MTL file into materials, in file order. Fields a material omits keep the SPEC §3.1
// defaults (Ka 0, Kd 0.8, Ks 0, Ke 0, Ns 1, d 1, illum 2). Texture maps (map_Ka, map_Kd, map_Ks,
// map_Ns, map_d, bump / map_bump / map_Bump, norm) keep their options (-s, -o, -clamp, -bm) and
// their path, resolved against the MTL file's folder; the scene loader loads the images. A map
// with any other option is ignored with a warning (and recorded in Material::texture_problems,
// which `--strict` turns into an error).
// A colour given as one number is grey (the MTL spec: "g and b are optional ... assumed equal to
// r"). `Tr` is 1 - d; `d` wins where both are given.
// Problems that still give a usable material (an illum other than 0/1/2, spectral colours, a
// duplicated name, statements before the first newmtl) append to `warnings`; anything malformed
// (bad or non-finite numbers, negative colours, d/Tr outside [0, 1], newmtl without a name, binary
// content, an unreadable file) throws InputError(path, "line N", ...).
std::vector<Material> load_mtl(const std::string& path, std::vector<std::string>& warnings);

// One MTL file as parse_mtl reads it: what load_mtl returns and appends, kept together so a
// library shared by several OBJ files can be read once (loaders/asset_cache.h).
struct MtlFile {
    std::string path;
    std::vector<Material> materials;
    std::vector<std::string> warnings;
};
// load_mtl into an MtlFile; throws the same InputErrors.
MtlFile parse_mtl(const std::string& path);

}  // namespace clshade
