// clshade — files that several scenes name, read once: parsed OBJ meshes, MTL libraries,
// environment images (decoded, and reduced per "resolution") and texture maps (decoded, with
// their MIP pyramids).
//
// `clshade batch` keeps one AssetCache for its whole run and passes it to load_scene, so two
// different scene files that name the same OBJ or the same sky parse or decode it once. What is
// cached is exactly what an uncached load computes before anything depends on the naming scene
// (an ObjFile is object space and double precision; the transform is applied per mesh by
// append_obj), so a scene loaded through the cache is identical to one loaded without it.
//
// Keys and freshness. An entry is keyed by the path as the scene resolved it (so every message
// and warning names the file the way that scene names it, exactly as an uncached load would) and
// stamped with the file's canonical path, size and modification time, taken before it is read.
// A lookup whose stamp differs re-reads the file; a parsed OBJ is also re-read when any MTL
// library it read or looked for changed, appeared or vanished.
//
// Failures. A file that fails to parse is cached as its InputError and every lookup rethrows it:
// OBJ and MTL errors name only that file and its line, so they are the same for every scene. An
// environment image's problems are cached without their scene: load_environment names the scene
// file and light of each lookup. Other exceptions (out of memory) are not cached.
//
// Memory. Entries are kept while their estimated size fits `budget_bytes`; past it the least
// recently used ones are dropped (and read again if named again). An entry larger than the
// budget is used by its own lookup and not kept.
//
// Thread safety: every member may be called from any thread. Lookups of different files run in
// parallel; a second lookup of a file being read waits for that read instead of reading it again.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>

#include "loaders/mtl_loader.h"
#include "loaders/obj_loader.h"

namespace clshade {

struct EnvironmentMap;
struct EnvironmentImage;  // loaders/environment.h
struct Texture;           // loaders/texture.h
enum class TextureKind : int;

class AssetCache {
public:
    static constexpr size_t kDefaultBudgetBytes = size_t(2) << 30;  // 2 GiB

    explicit AssetCache(size_t budget_bytes = kDefaultBudgetBytes);
    ~AssetCache();
    AssetCache(const AssetCache&) = delete;
    AssetCache& operator=(const AssetCache&) = delete;

    // parse_obj(path), with its MTL libraries read through mtl().
    std::shared_ptr<const ObjFile> obj(const std::string& path);
    // parse_mtl(path).
    std::shared_ptr<const MtlFile> mtl(const std::string& path);
    // decode_environment_image(path) (loaders/environment.h).
    std::shared_ptr<const EnvironmentImage> environment_image(const std::string& path);
    // load_texture(path, kind) (loaders/texture.h): a texture map's image and its MIP pyramid,
    // shared by every material and scene that names the file for the same kind of map.
    std::shared_ptr<const Texture> texture(const std::string& path, TextureKind kind);
    // `image`'s map reduced to W x H (reduce_environment): cached by the image's path, stamp and
    // the size, so scenes asking for the same resolution of one sky share one map.
    std::shared_ptr<const EnvironmentMap> reduced_environment(
        const std::shared_ptr<const EnvironmentImage>& image, int W, int H);

    // Lookups so far: `loaded` read (or reduced) the file, `reused` found it.
    struct Counts {
        size_t loaded = 0, reused = 0;
    };
    struct Stats {
        Counts obj, mtl, environment_image, environment_reduced, texture;
        size_t evicted = 0;  // entries dropped to stay within the budget
        // Files: OBJ + MTL + environment images + textures (reductions are derived, not read).
        size_t files_loaded() const {
            return obj.loaded + mtl.loaded + environment_image.loaded + texture.loaded;
        }
        size_t files_reused() const {
            return obj.reused + mtl.reused + environment_image.reused + texture.reused;
        }
    };
    Stats stats() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace clshade
