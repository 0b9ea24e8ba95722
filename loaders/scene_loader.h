// clshade — scene files (SPEC §2) and bare OBJ files, loaded into a Scene.
#pragma once

#include <string>

#include <nlohmann/json_fwd.hpp>

#include "loaders/scene.h"

namespace clshade {

class AssetCache;  // loaders/asset_cache.h

// Command-line overrides; 0 keeps the scene's value. Non-zero values are range-checked like the
// scene's own (1..16384, at most 64 Mpixels).
struct SceneLoadOptions {
    int width = 0, height = 0;
    bool strict = false;  // --strict: a missing texture or an unsupported map option is an error
};

// Loads a `.json` scene (SPEC §2) or a bare `.obj` (default camera framing its bounding box and a
// default light rig, each announced in scene.warnings). Any other extension is read as JSON.
// Throws InputError naming the file and the place (a key path such as `lights[2].raduis`, or
// `line L, column C` for malformed JSON) for every kind of bad input.
// With a cache, the OBJ files (and their MTL libraries) and environment images are read through
// it, so scenes that share them read them once; the scene, its warnings and its errors are the
// same as without (loaders/asset_cache.h).
Scene load_scene(const std::string& path, const SceneLoadOptions& opts = {},
                 AssetCache* cache = nullptr);

// The camera a bare OBJ gets: looks at the centre of `bounds` from direction
// normalize(0, 0.35, 1), far enough that the bounding sphere fits both fields of view with a
// margin; fov_y 40 and the given image size. Exposed so the CLI and tests can reuse it.
Camera frame_bounds(const Bounds& bounds, int width, int height);

// Reads and parses a JSON file the way scene files are read, for other JSON inputs (the batch
// manifest): a missing file, a syntax error (`line L, column C`) or a duplicate key (its key path)
// throws InputError(path, place, ...). `kind` names the file in messages ("manifest").
nlohmann::json read_json_file(const std::string& path, const char* kind);

}  // namespace clshade
