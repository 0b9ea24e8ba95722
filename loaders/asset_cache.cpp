// clshade — the asset cache (see asset_cache.h for what is cached, how it stays fresh and why
// cached failures are still reported per scene).
#include "loaders/asset_cache.h"

#include <algorithm>
#include <filesystem>
#include <future>
#include <map>
#include <optional>
#include <utility>
#include <vector>

#include "common/errors.h"
#include "loaders/environment.h"
#include "loaders/texture.h"

namespace clshade {

namespace {

namespace fs = std::filesystem;

constexpr int kTextureKinds = 4;  // TextureKind's values

// What a file was when it was read. A file that is not there (or not a regular file) has
// exists == false, which is itself a state to compare against (an MTL library that appears).
struct FileStamp {
    bool exists = false;
    std::string canonical;
    std::uintmax_t size = 0;
    long long mtime = 0;  // file_time_type ticks
    bool operator==(const FileStamp& o) const {
        return exists == o.exists && canonical == o.canonical && size == o.size && mtime == o.mtime;
    }
    bool operator!=(const FileStamp& o) const { return !(*this == o); }
};

FileStamp stamp_of(const std::string& path) {
    FileStamp s;
    std::error_code ec;
    if (!fs::is_regular_file(path, ec)) return s;
    const fs::path canonical = fs::canonical(path, ec);
    if (ec) return s;
    const std::uintmax_t size = fs::file_size(path, ec);
    if (ec) return s;
    const fs::file_time_type mtime = fs::last_write_time(path, ec);
    if (ec) return s;
    s.exists = true;
    s.canonical = canonical.string();
    s.size = size;
    s.mtime = static_cast<long long>(mtime.time_since_epoch().count());
    return s;
}

size_t bytes_of(const std::string& s) { return sizeof(std::string) + s.size(); }
size_t bytes_of(const std::vector<std::string>& v) {
    size_t b = 0;
    for (const std::string& s : v) b += bytes_of(s);
    return b;
}
size_t bytes_of(const std::vector<Material>& v) {
    size_t b = 0;
    for (const Material& m : v)
        b += sizeof(Material) + m.name.size() + m.map_Ka.path.size() + m.map_Kd.path.size() +
             m.map_Ks.path.size() + m.map_Ns.path.size() + m.map_d.path.size() +
             m.map_bump.path.size() + m.map_norm.path.size();
    return b;
}
size_t bytes_of(const ObjFile& f) {
    return sizeof(ObjFile) + f.positions.size() * (sizeof(glm::dvec3) + sizeof(size_t)) +
           f.normals.size() * (sizeof(glm::dvec3) + sizeof(size_t)) +
           f.texcoords.size() * sizeof(glm::dvec2) + f.triangles.size() * sizeof(ObjFile::Tri) +
           bytes_of(f.materials) + bytes_of(f.warnings) + bytes_of(f.dependencies);
}
size_t bytes_of(const MtlFile& f) {
    return sizeof(MtlFile) + bytes_of(f.materials) + bytes_of(f.warnings);
}
size_t bytes_of(const Texture& t) { return t.bytes(); }
size_t bytes_of(const EnvironmentMap& m) {
    return sizeof(EnvironmentMap) + m.rgb.size() * sizeof(float);
}
size_t bytes_of(const EnvironmentImage& i) {
    return sizeof(EnvironmentImage) + bytes_of(i.error) + (i.map ? bytes_of(*i.map) : 0);
}

}  // namespace

struct AssetCache::Impl {
    // A finished read: the value, or the InputError it raised (rethrown to every lookup).
    template <class T>
    struct Result {
        std::shared_ptr<const T> value;
        std::optional<InputError> error;
    };
    template <class T>
    struct Entry {
        FileStamp stamp;
        std::vector<std::pair<std::string, FileStamp>> dependencies;
        std::shared_future<Result<T>> result;
        bool ready = false;
        unsigned long long id = 0;  // which read filled it (a stale read must not)
        size_t bytes = 0;
        unsigned long long last_use = 0;
        // environment images only: reductions of this image, by (W, H)
        std::map<std::pair<int, int>, std::shared_ptr<const EnvironmentMap>> reduced;
    };
    template <class T>
    using Table = std::map<std::string, Entry<T>>;

    explicit Impl(size_t budget) : budget(budget) {}

    size_t budget;
    mutable std::mutex mutex;  // guards everything below
    Table<ObjFile> objs;
    Table<MtlFile> mtls;
    Table<EnvironmentImage> images;
    Table<Texture> textures[kTextureKinds];  // one table a TextureKind
    Stats stats;
    size_t bytes = 0;
    unsigned long long clock = 0;

    template <class T>
    static bool fresh(const Entry<T>& e, const FileStamp& stamp) {
        if (e.stamp != stamp) return false;
        if (!e.ready) return true;  // being read now under this stamp: wait for it
        for (const auto& [path, was] : e.dependencies)
            if (stamp_of(path) != was) return false;
        return true;
    }

    // Drops least recently used finished entries until the cache fits its budget. Caller holds
    // the mutex.
    void evict() {
        while (bytes > budget) {
            // The oldest finished entry of any table.
            unsigned long long oldest = ~0ull;
            int table = -1;
            std::string key;
            auto scan = [&](auto& t, int id) {
                for (auto& [k, e] : t)
                    if (e.ready && e.last_use < oldest) {
                        oldest = e.last_use;
                        table = id;
                        key = k;
                    }
            };
            scan(objs, 0);
            scan(mtls, 1);
            scan(images, 2);
            for (int k = 0; k < kTextureKinds; ++k) scan(textures[k], 3 + k);
            if (table < 0) return;
            auto drop = [&](auto& t) {
                auto it = t.find(key);
                bytes -= it->second.bytes;
                t.erase(it);
            };
            if (table == 0)
                drop(objs);
            else if (table == 1)
                drop(mtls);
            else if (table == 2)
                drop(images);
            else
                drop(textures[table - 3]);
            ++stats.evicted;
        }
    }

    // The cached value of `path` in `table`, or load(deps) once for it. `load` reports the other
    // files it read or looked for in `deps` (also when it throws), and those are watched too.
    template <class T, class Load>
    std::shared_ptr<const T> get(Table<T>& table, Counts& counts, const std::string& path,
                                 Load load) {
        const FileStamp stamp = stamp_of(path);  // before the read: a later change is seen
        std::promise<Result<T>> promise;
        std::shared_future<Result<T>> future;
        bool mine = false;
        unsigned long long id = 0;
        {
            std::lock_guard<std::mutex> lock(mutex);
            auto it = table.find(path);
            if (it != table.end() && stamp.exists && fresh(it->second, stamp)) {
                ++counts.reused;
                it->second.last_use = ++clock;
                future = it->second.result;
            } else {
                ++counts.loaded;
                if (it != table.end()) {
                    if (it->second.ready) bytes -= it->second.bytes;
                    table.erase(it);
                }
                future = promise.get_future().share();
                mine = true;
                if (stamp.exists) {  // a missing file is not cached: its load reports it
                    Entry<T>& e = table[path];
                    e.stamp = stamp;
                    e.result = future;
                    e.id = id = ++clock;
                    e.last_use = id;
                }
            }
        }
        if (mine) {
            Result<T> r;
            std::vector<std::string> deps;
            try {
                r.value = std::make_shared<const T>(load(deps));
            } catch (const InputError& e) {
                r.error = e;
            } catch (...) {  // not the file's fault (out of memory): not cached
                {
                    std::lock_guard<std::mutex> lock(mutex);
                    auto it = table.find(path);
                    if (it != table.end() && it->second.id == id && !it->second.ready)
                        table.erase(it);
                }
                promise.set_exception(std::current_exception());
                throw;
            }
            std::vector<std::pair<std::string, FileStamp>> dep_stamps;
            for (const std::string& d : deps) dep_stamps.emplace_back(d, stamp_of(d));
            const size_t size = r.value ? bytes_of(*r.value) : bytes_of(r.error->what());
            promise.set_value(r);
            std::lock_guard<std::mutex> lock(mutex);
            auto it = table.find(path);
            if (it != table.end() && it->second.id == id && !it->second.ready) {
                it->second.ready = true;
                it->second.dependencies = std::move(dep_stamps);
                it->second.bytes = size;
                bytes += size;
                evict();
            }
        }
        const Result<T>& r = future.get();
        if (r.error) throw *r.error;
        return r.value;
    }
};

AssetCache::AssetCache(size_t budget_bytes) : impl_(std::make_unique<Impl>(budget_bytes)) {}
AssetCache::~AssetCache() = default;

std::shared_ptr<const ObjFile> AssetCache::obj(const std::string& path) {
    return impl_->get(impl_->objs, impl_->stats.obj, path, [&](std::vector<std::string>& deps) {
        // The libraries are read through this cache (another OBJ may share them) and watched.
        const MtlReader read_mtl = [&](const std::string& mtl_path) {
            deps.push_back(mtl_path);
            return mtl(mtl_path);
        };
        ObjFile f = parse_obj(path, read_mtl);
        for (const std::string& d : f.dependencies)  // also the libraries looked for and missing
            if (std::find(deps.begin(), deps.end(), d) == deps.end()) deps.push_back(d);
        return f;
    });
}

std::shared_ptr<const MtlFile> AssetCache::mtl(const std::string& path) {
    return impl_->get(impl_->mtls, impl_->stats.mtl, path,
                      [&](std::vector<std::string>&) { return parse_mtl(path); });
}

std::shared_ptr<const EnvironmentImage> AssetCache::environment_image(const std::string& path) {
    return impl_->get(impl_->images, impl_->stats.environment_image, path,
                      [&](std::vector<std::string>&) { return decode_environment_image(path); });
}

std::shared_ptr<const Texture> AssetCache::texture(const std::string& path, TextureKind kind) {
    const int k = static_cast<int>(kind);
    return impl_->get(impl_->textures[k], impl_->stats.texture, path,
                      [&](std::vector<std::string>&) { return load_texture(path, kind); });
}

std::shared_ptr<const EnvironmentMap> AssetCache::reduced_environment(
    const std::shared_ptr<const EnvironmentImage>& image, int W, int H) {
    const std::pair<int, int> size(W, H);
    // The image's entry holds its reductions, so they go (and are re-made) with it.
    auto entry_of_image = [&]() -> Impl::Entry<EnvironmentImage>* {
        auto it = impl_->images.find(image->path);
        if (it == impl_->images.end() || !it->second.ready ||
            it->second.result.get().value != image)
            return nullptr;
        return &it->second;
    };
    {
        std::lock_guard<std::mutex> lock(impl_->mutex);
        if (Impl::Entry<EnvironmentImage>* e = entry_of_image()) {
            auto r = e->reduced.find(size);
            if (r != e->reduced.end()) {
                ++impl_->stats.environment_reduced.reused;
                e->last_use = ++impl_->clock;
                return r->second;
            }
        }
        ++impl_->stats.environment_reduced.loaded;
    }
    auto map = std::make_shared<const EnvironmentMap>(reduce_environment(*image->map, W, H));
    std::lock_guard<std::mutex> lock(impl_->mutex);
    if (Impl::Entry<EnvironmentImage>* e = entry_of_image()) {
        if (e->reduced.emplace(size, map).second) {
            const size_t b = bytes_of(*map);
            e->bytes += b;
            impl_->bytes += b;
            impl_->evict();
        }
    }
    return map;
}

AssetCache::Stats AssetCache::stats() const {
    std::lock_guard<std::mutex> lock(impl_->mutex);
    return impl_->stats;
}

}  // namespace clshade
