// clshade — Wavefront OBJ meshes, flattened into the world-space Scene.
//
// Why the OBJ text is parsed here and not by tinyobjloader's LoadObj: the Debian build
// (2.0.0rc10) was checked against what SPEC §5 and the loader issue ask for and falls short in
// ways a pre-scan cannot patch without re-parsing every line anyway:
//   - `mtllib a.mtl b.mtl` loads only a.mtl (it stops at the first file that opens);
//   - `usemtl my red` looks up "my" (names end at the first space);
//   - indices go through atoi, so `f 99999999999 1 2` wraps to an arbitrary index (only a warning);
//   - quads are split along the shorter diagonal, wrong for a concave quad;
//   - errors carry no line number, and malformed numbers read as 0.
// So this file reads OBJ statements itself, strictly, with a line number on every error; MTL
// libraries go through mtl_loader.cpp (which uses tinyobjloader's texture-option parser) and
// polygons through triangulate.cpp.
//
// How it reads (issue 9, "loading at the speed of the disk"). The file is read with pread in
// windows of kWindowChunks chunks of about kChunkBytes, each split at a line boundary (the next
// window is read while this one is parsed); the chunks of a window are parsed on all cores
// (common/parallel.h), in place, with no allocation per line, into compact per-chunk arrays
// (positions and normals in double precision, 32-bit indices). A chunk does not know how many
// `v`/`vn`/`vt` came before it, nor its first line number: it counts its own, keeps its relative
// indices (`f -1 -2 -3`) to fix up, and records `usemtl`/`mtllib`/unknown statements as events.
// The chunks are then merged in file order on one thread, which replays their events and counts
// their data (copied into the file's arrays on all cores). A chunk that met anything unusual
// (any malformed statement, a relative index reaching before the chunk) is parsed again at its
// merge, in file order, with everything before it known, by the same code with the exact checks
// of a one-line-at-a-time reader: so an error is always the first one in the file and its
// message is the same as a single-threaded parse's. The rules the reader kept:
//   1. binary content anywhere in the file wins over every other error (it is checked first);
//   2. then the first malformed line, or MTL library error, in file order;
//   3. then, once the whole file is read, the first face naming a `v`/`vn`/`vt` past the end
//      (forward references are legal OBJ): that chunk is read again from the file to name it;
//   4. then "no faces"; then (load_obj_into, append_obj) what placing the mesh finds.
// The chunk size is fixed (not a function of the thread count), so the chunks, and everything
// computed from them, are the same on any machine; the merge makes the result independent of
// the chunking anyway (tests/loaders_obj_chunked_test.cpp parses with tiny chunks and compares
// with the reader this one replaced). CLSHADE_LOAD_THREADS (default: every core) and
// CLSHADE_LOAD_CHUNK_BYTES override both.
//
// load_obj_into does not build the ObjFile of parse_obj (whose size_t triangles alone take 64
// bytes each): one window's faces go into the Scene (Appender, the same code append_obj runs)
// while the next window is parsed, as long as every vertex they name has been read; from the
// first chunk with a forward reference on, faces are kept and placed at the end. Either way the
// same values in the same order, and the file is never whole in memory.
#include "loaders/obj_loader.h"

#include <sys/mman.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <limits>
#include <map>
#include <new>
#include <set>
#include <string_view>

#include "common/errors.h"
#include "common/parallel.h"
#include "loaders/mtl_loader.h"
#include "loaders/text_lines.h"
#include "loaders/triangulate.h"

namespace clshade {

namespace {

namespace fs = std::filesystem;

constexpr std::uint32_t kNoRef = 0xFFFFFFFFu;     // no `vn` (or `vt`) at a corner
constexpr std::uint64_t kMaxCount = 0xFFFFFFFEu;  // `v`s, `vn`s, `vt`s a file may have (32-bit)
// A corner's refs: its `v`, its `vn` and its `vt` (kNoRef: none), kRefs uint32 a corner.
constexpr size_t kRefs = 3;
constexpr size_t kChunkBytes = size_t(1) << 16;    // parse work items (64 KB)
constexpr size_t kWindowChunks = 16;               // chunks read and parsed together
constexpr size_t kMaxLineBytes = size_t(1) << 28;  // 256 MiB: no OBJ line is longer

size_t env_size(const char* name, size_t fallback) {
    const char* s = std::getenv(name);
    if (!s || !*s) return fallback;
    char* end = nullptr;
    const unsigned long long v = std::strtoull(s, &end, 10);
    return (end && *end == '\0') ? static_cast<size_t>(v) : fallback;
}

// ---- storage ------------------------------------------------------------------------------------

// Memory straight from the kernel, so that what is released is given back (RSS falls) at once.
class MappedBytes {
public:
    MappedBytes() = default;
    explicit MappedBytes(size_t n) : size_(n) {
        if (n == 0) return;
        void* p = ::mmap(nullptr, n, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
        if (p == MAP_FAILED) throw std::bad_alloc();
        data_ = static_cast<char*>(p);
    }
    MappedBytes(MappedBytes&& o) noexcept : data_(o.data_), size_(o.size_) { o.data_ = nullptr; }
    MappedBytes& operator=(MappedBytes&& o) noexcept {
        std::swap(data_, o.data_);
        std::swap(size_, o.size_);
        return *this;
    }
    MappedBytes(const MappedBytes&) = delete;
    ~MappedBytes() {
        if (data_) ::munmap(data_, size_);
    }
    char* data() const { return data_; }
    size_t size() const { return size_; }

private:
    char* data_ = nullptr;
    size_t size_ = 0;
};

// An append-only array in fixed pages: no reallocation (so no moment with two copies) and no
// slack beyond the last page; pages can be released from the front once read.
template <typename T, unsigned Shift>
class Paged {
public:
    static constexpr size_t kPage = size_t(1) << Shift;
    size_t size() const { return size_; }
    T& operator[](size_t i) { return page(i >> Shift)[i & (kPage - 1)]; }
    const T& operator[](size_t i) const { return page(i >> Shift)[i & (kPage - 1)]; }
    // Makes room for n elements in all (their values are set with write).
    void grow(size_t n) {
        while ((pages_.size() << Shift) < n) pages_.emplace_back(kPage * sizeof(T));
        size_ = std::max(size_, n);
    }
    // Sets elements [at, at + n); different threads may write different ranges at once.
    void write(size_t at, const T* src, size_t n) {
        while (n > 0) {
            const size_t in = at & (kPage - 1), take = std::min(n, kPage - in);
            std::memcpy(page(at >> Shift) + in, src, take * sizeof(T));
            src += take;
            n -= take;
            at += take;
        }
    }
    // Gives back the pages wholly below element i (they must not be read again).
    void release_below(size_t i) {
        for (size_t p = released_; p < pages_.size() && (p + 1) * kPage <= i; ++p, ++released_)
            pages_[p] = MappedBytes();
    }

private:
    T* page(size_t p) const { return reinterpret_cast<T*>(pages_[p].data()); }
    std::vector<MappedBytes> pages_;
    size_t size_ = 0, released_ = 0;
};

struct D3 {
    double x, y, z;
};
struct D2 {
    double u, v;
};

// Faces in order as runs of the same corner count (one run for an all-triangle mesh).
struct Run {
    std::uint64_t faces;
    std::uint32_t corners;
};
void add_faces(std::vector<Run>& runs, std::uint32_t corners, std::uint64_t faces) {
    if (!runs.empty() && runs.back().corners == corners)
        runs.back().faces += faces;
    else
        runs.push_back({faces, corners});
}

// A relative index of a chunk parsed without knowing what came before: the global index is the
// count before the chunk plus `local` (the chunk's own count plus the index, maybe negative).
struct Fixup {
    std::uint32_t slot;  // into Chunk::refs: slot % kRefs 0 = a vertex, 1 = a normal, 2 = a `vt`
    std::int64_t local;
};

struct Event {
    enum Kind : std::uint8_t { kUsemtl, kMtllib, kUnknown } kind;
    std::uint32_t line;          // in the chunk, 0-based
    std::uint64_t face;          // faces of the chunk before it
    std::uint32_t text, length;  // into Chunk::pool: the name, the libraries, the keyword
};

// One piece of the file, between line boundaries, and what parsing it gave.
struct Chunk {
    const char* begin = nullptr;
    const char* end = nullptr;
    std::uint64_t offset = 0;  // in the file
    size_t binary_at = 0;      // the first non-text byte, or size(); newlines before it
    size_t newlines = 0;
    bool bailed = false;  // to be parsed again, exactly, at its merge
    size_t lines = 0;     // physical lines
    std::vector<D3> positions, normals;
    std::vector<std::uint32_t> position_line, normal_line;  // 0-based in the chunk
    std::vector<D2> texcoords;        // every `vt`: u, v (v = 0 where only u is given)
    std::vector<std::uint32_t> refs;  // per corner: v, vn, vt (kNoRef: none)
    std::vector<Run> runs;
    std::uint64_t faces = 0;
    std::vector<Fixup> fixups;
    std::int64_t max_v = -1, max_vn = -1, max_vt = -1;  // highest positive index, 0-based
    std::vector<Event> events;
    std::string pool;
    std::set<std::string, std::less<>> unknown;  // keywords already in events
    // Set by the merge: where the chunk's data goes in the file's arrays; whether its faces go
    // straight to the scene (then they are not kept).
    std::uint64_t base_v = 0, base_vn = 0, base_vt = 0, base_refs = 0;
    bool streamed = false;

    size_t size() const { return static_cast<size_t>(end - begin); }
    void clear_results() {
        bailed = false;
        lines = 0;
        positions.clear();
        normals.clear();
        position_line.clear();
        normal_line.clear();
        texcoords.clear();
        refs.clear();
        runs.clear();
        faces = 0;
        fixups.clear();
        max_v = max_vn = max_vt = -1;
        events.clear();
        pool.clear();
        unknown.clear();
    }
};

// What the merge keeps of every chunk: where it was, what came before it, its highest indices.
struct ChunkInfo {
    std::uint64_t offset, size;
    size_t first_line;  // 1-based
    std::uint64_t base_v, base_vn;
    std::int64_t max_v, max_vn, max_vt;
};

struct Bail {};  // a chunk met something its parallel parse leaves to the exact one

// The 0-based index an OBJ index i (not 0) names, `count` being how many were defined before its
// line (relative indices count back from there). The fast and the exact path both resolve so.
inline long long resolve_index(long long i, long long count) {
    if (i < 0) return static_cast<long long>(count) + i;
    return i - 1;  // checked against the final count once the file is read
}

bool is_group_keyword(std::string_view k) {
    // Grouping and display state: no effect on the flattened triangle soup.
    return k == "g" || k == "o" || k == "s" || k == "mg" || k == "usemap" || k == "maplib" ||
           k == "shadow_obj" || k == "trace_obj" || k == "lod" || k == "bevel" || k == "c_interp" ||
           k == "d_interp";
}

// ---- placing a parsed file into a Scene ---------------------------------------------------------

template <typename T>
void reserve_more(std::vector<T>& v, size_t more) {  // geometric, for scenes of many meshes
    const size_t need = v.size() + more;
    if (need > v.capacity()) v.reserve(std::max(need, 2 * v.capacity()));
}

// Places the triangles of one parsed file into a scene, one at a time, in file order: world-space
// positions (transformed), normals (inverse transpose, normalised), only the vertices faces use,
// in first-use order. append_obj feeds it an ObjFile; load_obj_into feeds it while the file is
// still being read. Either way the same arithmetic in the same order. The caller restores the
// scene if anything throws (all or nothing).
class Appender {
public:
    static bool singular(const glm::dmat4& transform) {
        const double det = glm::determinant(glm::dmat3(transform));
        return !std::isfinite(det) || std::abs(det) < 1e-300;
    }

    Appender(Scene& scene, const std::string& path, const glm::dmat4& transform)
        : scene_(scene), path_(path), transform_(transform) {
        const glm::dmat3 linear(transform);
        const double det = glm::determinant(linear);
        if (singular(transform))
            throw InputError(path, "", "the mesh transform is singular (a zero scale?)");
        const glm::dmat3 normal_matrix = glm::transpose(glm::inverse(linear));
        normal_matrix_ = normal_matrix;
        mirrored_ = det < 0.0;  // keep the winding consistent with the transformed normals
        if (scene.materials.empty()) scene.materials.push_back(Material{});
        material_base_ = scene.materials.size();
        first_triangle_ = scene.triangles.size();
    }

    void reserve(size_t triangles, size_t positions, size_t normals, size_t texcoords = 0) {
        reserve_more(scene_.triangles, triangles);
        reserve_more(scene_.positions, positions);
        reserve_more(scene_.normals, normals);
        reserve_more(scene_.texcoords, texcoords);
    }
    // The file's `v`, `vn` and `vt` counts so far (the maps of the ones already placed grow with
    // them).
    void track(size_t positions, size_t normals, size_t texcoords) {
        if (v_global_.size() < positions) v_global_.resize(positions, Triangle::kNoNormal);
        if (vn_global_.size() < normals) {
            vn_global_.resize(normals, Triangle::kNoNormal);
            vn_zero_.resize(normals, 0);
        }
        if (vt_global_.size() < texcoords) vt_global_.resize(texcoords, Triangle::kNoTexcoord);
    }

    // One triangle; ot.material indexes the file's materials (or, for load_obj_into, is a
    // `usemtl` slot that finish maps).
    template <typename Obj>
    void triangle(const Obj& obj, const ObjFile::Tri& ot) {
        Triangle t;
        t.material = ot.material == ObjFile::kNone
                         ? 0u
                         : static_cast<std::uint32_t>(material_base_ + ot.material);
        bool flat = ot.flat;
        for (int c = 0; c < 3; ++c) {
            t.vertex[c] = vertex(obj, ot.v[c]);
            t.normal[c] = flat ? Triangle::kNoNormal : normal(obj, ot.vn[c]);
            if (t.normal[c] == Triangle::kNoNormal) flat = true;
        }
        if (flat) t.normal[0] = t.normal[1] = t.normal[2] = Triangle::kNoNormal;
        // Texture coordinates: all three corners' `vt`, or none (a face missing one at some
        // corner is untextured: it shades with the material's constants).
        bool textured = true;
        for (int c = 0; c < 3; ++c) textured &= ot.vt[c] != ObjFile::kNone;
        for (int c = 0; c < 3; ++c)
            t.texcoord[c] = textured ? texcoord(obj, ot.vt[c]) : Triangle::kNoTexcoord;
        if (mirrored_) {
            std::swap(t.vertex[1], t.vertex[2]);
            std::swap(t.normal[1], t.normal[2]);
            std::swap(t.texcoord[1], t.texcoord[2]);
        }
        scene_.triangles.push_back(t);
        ++added_;
    }

    // The file's materials and warnings (after the scene's own, then the zero-length normal's);
    // `slot_material` maps the slots triangle() was given. Returns the triangles added.
    size_t finish(const std::vector<Material>& materials, const std::vector<std::string>& warnings,
                  const std::vector<size_t>* slot_material) {
        scene_.materials.insert(scene_.materials.end(), materials.begin(), materials.end());
        for (const std::string& w : warnings) push_warning(w);
        if (!zero_normal_warning_.empty()) push_warning(zero_normal_warning_);
        if (slot_material && !slot_material->empty()) {
            for (size_t i = first_triangle_; i < scene_.triangles.size(); ++i) {
                std::uint32_t& m = scene_.triangles[i].material;
                if (m == 0) continue;
                const size_t local = (*slot_material)[m - material_base_];
                m = local == ObjFile::kNone ? 0u
                                            : static_cast<std::uint32_t>(material_base_ + local);
            }
        }
        if (added_ == 0)
            throw InputError(path_, "", "the OBJ holds no triangles (every face is degenerate)");
        ++scene_.mesh_count;
        return added_;
    }

private:
    void push_warning(const std::string& w) {
        // The same OBJ may be instanced by several meshes: say each thing once.
        for (const std::string& old : scene_.warnings)
            if (old == w) return;
        scene_.warnings.push_back(w);
    }
    [[noreturn]] void fail(size_t line, const std::string& what) const {
        throw InputError(path_, "line " + std::to_string(line), what);
    }

    template <typename Obj>
    std::uint32_t vertex(const Obj& obj, size_t i) {
        constexpr double kFloatMax = static_cast<double>(std::numeric_limits<float>::max());
        std::uint32_t& g = v_global_[i];
        if (g == Triangle::kNoNormal) {
            const glm::dvec3 w = glm::dvec3(transform_ * glm::dvec4(obj.position(i), 1.0));
            if (!(std::abs(w.x) <= kFloatMax && std::abs(w.y) <= kFloatMax &&
                  std::abs(w.z) <= kFloatMax))
                fail(obj.position_line(i), "vertex is outside the float range once transformed");
            if (scene_.positions.size() >= Triangle::kNoNormal)
                throw InputError(path_, "", "too many vertices in the scene");
            g = static_cast<std::uint32_t>(scene_.positions.size());
            scene_.positions.emplace_back(w);
            scene_.bounds.extend(glm::vec3(w));
        }
        return g;
    }

    template <typename Obj>
    std::uint32_t normal(const Obj& obj, size_t k) {
        if (vn_global_[k] == Triangle::kNoNormal && !vn_zero_[k]) {
            const glm::dvec3 w = normal_matrix_ * obj.normal(k);
            const double len = glm::length(w);
            if (!(len > 1e-30) || !std::isfinite(len)) {
                vn_zero_[k] = 1;
                if (zero_normal_warning_.empty())
                    zero_normal_warning_ = path_ + ": line " + std::to_string(obj.normal_line(k)) +
                                           ": zero-length normal: faces using it are shaded flat";
            } else {
                if (scene_.normals.size() >= Triangle::kNoNormal)
                    throw InputError(path_, "", "too many normals in the scene");
                vn_global_[k] = static_cast<std::uint32_t>(scene_.normals.size());
                scene_.normals.emplace_back(glm::vec3(w / len));
            }
        }
        return vn_global_[k];
    }

    template <typename Obj>
    std::uint32_t texcoord(const Obj& obj, size_t k) {
        std::uint32_t& g = vt_global_[k];
        if (g == Triangle::kNoTexcoord) {
            if (scene_.texcoords.size() >= Triangle::kNoTexcoord)
                throw InputError(path_, "", "too many texture coordinates in the scene");
            g = static_cast<std::uint32_t>(scene_.texcoords.size());
            scene_.texcoords.emplace_back(glm::vec2(obj.texcoord(k)));
        }
        return g;
    }

    Scene& scene_;
    std::string path_;
    glm::dmat4 transform_;
    glm::dmat3 normal_matrix_;
    bool mirrored_ = false;
    size_t material_base_ = 0, first_triangle_ = 0, added_ = 0;
    std::vector<std::uint32_t> v_global_, vn_global_, vt_global_;  // file index -> scene index
    std::vector<char> vn_zero_;
    std::string zero_normal_warning_;  // said once, after the file's own warnings
};

// ---- the reader ---------------------------------------------------------------------------------

// One OBJ file, read and checked, in the compact form both parse_obj and load_obj_into start from.
class ObjReader {
public:
    ObjReader(const std::string& path, const MtlReader& read_mtl)
        : path_(path), folder_(fs::path(path).parent_path()), read_mtl_(read_mtl) {}

    // The whole file; throws InputError by the rules at the top of this file. With `stream`,
    // each window's faces go into it as soon as everything they name is known (the first chunk
    // with a forward reference ends that: its faces and all later ones wait for the end).
    void read(Appender* stream = nullptr);

    const std::string& path() const { return path_; }
    const std::vector<Material>& materials() const { return materials_; }
    const std::vector<std::string>& warnings() const { return warnings_; }
    std::vector<std::string>& dependencies() { return dependencies_; }
    size_t position_count() const { return positions_.size(); }
    size_t normal_count() const { return normals_.size(); }
    size_t texcoord_count() const { return texcoords_.size(); }
    glm::dvec3 position(size_t i) const {
        const D3& p = positions_[i];
        return glm::dvec3(p.x, p.y, p.z);
    }
    glm::dvec3 normal(size_t i) const {
        const D3& p = normals_[i];
        return glm::dvec3(p.x, p.y, p.z);
    }
    glm::dvec2 texcoord(size_t i) const {
        const D2& t = texcoords_[i];
        return glm::dvec2(t.u, t.v);
    }
    size_t position_line(size_t i) const { return line_of(i, false); }
    size_t normal_line(size_t i) const { return line_of(i, true); }
    size_t triangle_bound() const {  // ear clipping gives at most n - 2 triangles
        size_t n = 0;
        for (const Run& r : runs_) n += static_cast<size_t>(r.faces) * (r.corners - 2);
        return n;
    }
    // Every triangle not streamed yet, in file order, as ObjFile::Tri (material: the file's, or
    // with !resolved the `usemtl` slot); the face data is given back as it is read.
    template <typename F>
    void for_each_triangle(F&& emit, bool resolved);
    const std::vector<size_t>& slot_material() const { return slot_material_; }

private:
    friend class ChunkParser;

    [[noreturn]] void fail(size_t line, const std::string& what) const {
        throw InputError(path_, "line " + std::to_string(line), what);
    }
    void warn(const std::string& what) { push_warning(path_ + ": " + what); }
    void warn(size_t line, const std::string& what) {
        push_warning(path_ + ": line " + std::to_string(line) + ": " + what);
    }
    void push_warning(const std::string& w) {
        for (const std::string& old : warnings_)
            if (old == w) return;
        warnings_.push_back(w);
    }

    template <typename Prefetch>
    void parse_window(std::vector<Chunk>& chunks, size_t count, int threads, Prefetch&& prefetch);
    void merge(Chunk& c);
    void commit(Chunk& c, size_t first_line);
    void copy_window(std::vector<Chunk>& chunks, size_t count, int threads);
    void stream_window(std::vector<Chunk>& chunks, size_t count);
    template <typename Ref, typename F>
    void face(size_t n, Ref&& ref, bool resolved, F&& emit);
    void apply(Event::Kind kind, size_t line, std::uint64_t face, std::string_view text);
    void set_slot(std::uint64_t face, int slot);
    void load_mtllib(size_t line, const std::string& rest);
    void name_forward_reference(const text::FileReader& file, const ChunkInfo& chunk) const;
    std::vector<size_t> resolve_materials();
    size_t line_of(std::uint64_t i, bool normal) const;

    std::string path_;
    fs::path folder_;
    const MtlReader read_mtl_;

    // Merged so far: counts, lines, and the data in file order.
    std::uint64_t nv_ = 0, nvn_ = 0, nvt_ = 0, faces_ = 0, refs_count_ = 0;
    size_t next_line_ = 1;        // the first line of the next chunk
    size_t newlines_ = 0;         // '\n' bytes before it (binary content is reported by those)
    std::exception_ptr pending_;  // the first error, held until no binary content follows it
    std::vector<ChunkInfo> chunks_;
    Paged<D3, 17> positions_, normals_;
    Paged<D2, 17> texcoords_;
    Paged<std::uint32_t, 20> position_line_, normal_line_;  // in their chunk
    Paged<std::uint32_t, 20> refs_;
    std::vector<Run> runs_;
    struct SlotChange {
        std::uint64_t face;  // from this face on
        int slot;
    };
    std::vector<SlotChange> changes_;
    std::vector<size_t> slot_material_;

    // Walking the faces (streamed, then the rest): the next face and its `usemtl` slot.
    std::uint64_t walk_face_ = 0;
    size_t walk_change_ = 0;
    int walk_slot_ = -1;
    std::vector<glm::dvec3> polygon_;
    Appender* stream_ = nullptr;
    std::uint64_t file_size_ = 0;
    bool reserved_ = false;            // room made in the scene
    bool streaming_ = false;           // chunks still go to stream_ (no forward reference yet)
    std::exception_ptr append_error_;  // stream_'s first error: thrown after the file's own

    // Materials: names met in `usemtl` (slots), and the ones this OBJ's MTLs define.
    std::vector<std::string> material_names_;
    std::map<std::string, int> material_slot_;
    std::map<std::string, size_t> defined_;  // name -> index into materials_
    std::set<std::string> loaded_mtl_;
    bool missing_mtl_ = false;
    std::set<std::string> ignored_keywords_;
    std::vector<Material> materials_;
    std::vector<std::string> warnings_;
    std::vector<std::string> dependencies_;
};

// Parses one chunk. Parallel (exact == nullptr): knows nothing before the chunk, and throws Bail
// at anything unusual. Exact: runs at the chunk's merge with the reader's state and checks every
// line as a one-line-at-a-time reader would, with its messages (the slow path is that reader).
class ChunkParser {
public:
    ChunkParser(Chunk& c, ObjReader* exact) : c_(c), exact_(exact) {
        if (exact) {
            base_v_ = exact->nv_;
            base_vn_ = exact->nvn_;
            base_vt_ = exact->nvt_;
            first_line_ = exact->next_line_;
        }
    }

    void run() {
        const char* p = c_.begin;
        if (c_.offset == 0 && c_.size() >= 3 && std::memcmp(p, "\xEF\xBB\xBF", 3) == 0)
            p += 3;  // a UTF-8 byte-order mark (Windows editors)
        text::LineWalker walker(p, c_.end);
        const char *b, *e;
        size_t number;
        while (walker.next(b, e, number)) line(b, e, static_cast<std::uint32_t>(number));
        c_.lines = walker.lines();
    }

private:
    void line(const char* b, const char* e, std::uint32_t number);
    bool vertex(const char* p, const char* e, std::uint32_t number);
    bool normal(const char* p, const char* e, std::uint32_t number);
    bool texcoord(const char* p, const char* e);
    bool face(const char* p, const char* e);
    bool corner(const char*& p, const char* e, std::int64_t& mv, std::int64_t& mvn,
                std::int64_t& mvt);
    bool reference(long long i, std::uint64_t local_count, std::uint64_t base, std::int64_t& max,
                   size_t slot, std::uint32_t& out);
    void other(std::string_view key, const char* line, const char* e, std::uint32_t number);
    void event(Event::Kind kind, std::uint32_t number, const char* b, const char* e);
    void unusual(const char* b, const char* e, std::uint32_t number);

    // The exact path: the one-line-at-a-time reader's statements, for lines the fast path did
    // not take (it throws the error they hold).
    void slow_line(const std::string& line, std::uint32_t number);
    void slow_face(size_t line, const std::vector<std::string>& t);
    long long slow_index(size_t line, const std::string& tok, std::uint64_t count,
                         const char* what) const;
    double slow_number(size_t line, const char* what, const std::string& tok) const {
        double v = 0.0;
        if (!text::parse_double(tok, v))
            exact_->fail(line, std::string(what) + ": '" + tok + "' is not a number");
        if (!std::isfinite(v))
            exact_->fail(line, std::string(what) + ": " + tok + " is not finite (NaN or infinity)");
        return v;
    }

    Chunk& c_;
    ObjReader* exact_;
    std::uint64_t base_v_ = 0, base_vn_ = 0, base_vt_ = 0;
    size_t first_line_ = 0;
};

// Numbers of a `v`/`vn`/`vt` line up to a comment token: at most `most` of them, all finite.
// Returns how many, or -1 for more than `most` or a token that is not a finite number.
inline int numbers(const char* p, const char* e, double* out, int keep, int most) {
    int c = 0;
    for (;;) {
        while (p < e && text::is_blank(*p)) ++p;
        if (p == e || *p == '#') return c;
        if (c == most) return -1;
        double v;
        if (!text::parse_double_token(p, e, v) || !std::isfinite(v)) return -1;
        if (c < keep) out[c] = v;
        ++c;
    }
}

bool ChunkParser::vertex(const char* p, const char* e, std::uint32_t number) {
    double x[3];
    const int c = numbers(p, e, x, 3, 7);  // x y z [w] or x y z r g b
    if (c < 3) return false;
    c_.positions.push_back({x[0], x[1], x[2]});
    c_.position_line.push_back(number);
    return true;
}

bool ChunkParser::normal(const char* p, const char* e, std::uint32_t number) {
    double x[3];
    if (numbers(p, e, x, 3, 3) != 3) return false;
    c_.normals.push_back({x[0], x[1], x[2]});
    c_.normal_line.push_back(number);
    return true;
}

bool ChunkParser::texcoord(const char* p, const char* e) {
    double x[2] = {0.0, 0.0};  // u [v [w]]: v is 0 where only u is given; w is dropped
    if (numbers(p, e, x, 2, 3) < 1) return false;
    c_.texcoords.push_back({x[0], x[1]});
    return true;
}

// A `v`, `vn` or `vt` index: positive ones are final (checked against the file's counts at the
// end), relative ones are resolved now (exact) or fixed up at the merge (parallel).
bool ChunkParser::reference(long long i, std::uint64_t local_count, std::uint64_t base,
                            std::int64_t& max, size_t slot, std::uint32_t& out) {
    if (i > 0) {
        const std::uint64_t r = static_cast<std::uint64_t>(resolve_index(i, 0));
        max = std::max(max, static_cast<std::int64_t>(r));
        out = r < kNoRef ? static_cast<std::uint32_t>(r) : kNoRef - 1;  // past kMaxCount: an error
        return true;
    }
    const std::int64_t local = resolve_index(i, static_cast<long long>(local_count));
    if (exact_) {
        if (static_cast<std::int64_t>(base) + local < 0) return false;
        out = static_cast<std::uint32_t>(static_cast<std::int64_t>(base) + local);
    } else {
        c_.fixups.push_back({static_cast<std::uint32_t>(slot), local});
        out = 0;
    }
    return true;
}

// v | v/vt | v//vn | v/vt/vn: the token at p, which ends at a blank or e; p is left there.
bool ChunkParser::corner(const char*& p, const char* e, std::int64_t& mv, std::int64_t& mvn,
                         std::int64_t& mvt) {
    auto at_end = [&] { return p == e || text::is_blank(*p); };
    long long i;
    if (!text::parse_int_prefix(p, e, i) || i == 0) return false;
    std::uint32_t v, vn = kNoRef, vt = kNoRef;
    if (!reference(i, c_.positions.size(), base_v_, mv, c_.refs.size(), v)) return false;
    if (!at_end()) {
        if (*p != '/') return false;
        ++p;                         // the texture part
        if (at_end()) return false;  // "1/": an empty texture index
        if (*p != '/') {
            if (!text::parse_int_prefix(p, e, i) || i == 0) return false;
            if (!reference(i, c_.texcoords.size(), base_vt_, mvt, c_.refs.size() + 2, vt))
                return false;
        }
        if (!at_end()) {
            if (*p != '/') return false;
            ++p;  // the normal part: not empty, and the last
            if (!text::parse_int_prefix(p, e, i) || i == 0 || !at_end()) return false;
            if (!reference(i, c_.normals.size(), base_vn_, mvn, c_.refs.size() + 1, vn))
                return false;
        }
    }
    c_.refs.push_back(v);
    c_.refs.push_back(vn);
    c_.refs.push_back(vt);
    return true;
}

bool ChunkParser::face(const char* p, const char* e) {
    const size_t mark = c_.refs.size(), fixups = c_.fixups.size();
    std::int64_t mv = c_.max_v, mvn = c_.max_vn, mvt = c_.max_vt;
    std::uint32_t n = 0;
    bool ok = true;
    for (;;) {
        while (p < e && text::is_blank(*p)) ++p;
        if (p == e || *p == '#') break;  // a trailing comment
        if (!corner(p, e, mv, mvn, mvt)) {
            ok = false;
            break;
        }
        ++n;
    }
    if (!ok || n < 3) {
        c_.refs.resize(mark);
        c_.fixups.resize(fixups);
        return false;
    }
    c_.max_v = mv;
    c_.max_vn = mvn;
    c_.max_vt = mvt;
    add_faces(c_.runs, n, 1);
    ++c_.faces;
    return true;
}

void ChunkParser::line(const char* b, const char* e, std::uint32_t number) {
    const char* const whole = b;
    while (b < e && text::is_blank(*b)) ++b;
    if (b == e || *b == '#') return;
    const char* k = b;
    while (b < e && !text::is_blank(*b)) ++b;
    const std::string_view key(k, static_cast<size_t>(b - k));
    bool ok;
    if (key == "f" || key == "fo")
        ok = face(b, e);
    else if (key == "v")
        ok = vertex(b, e, number);
    else if (key == "vn")
        ok = normal(b, e, number);
    else if (key == "vt")
        ok = texcoord(b, e);
    else
        return other(key, whole, e, number);
    if (!ok) unusual(whole, e, number);
}

void ChunkParser::other(std::string_view key, const char* line, const char* e,
                        std::uint32_t number) {
    if (key == "usemtl" || key == "mtllib") {
        const char* b = line;
        text::rest_after_keyword(b, e);
        event(key == "usemtl" ? Event::kUsemtl : Event::kMtllib, number, b, e);
    } else if (!is_group_keyword(key) && c_.unknown.find(key) == c_.unknown.end()) {
        // l, p, vp, curv, surf, ... or an unknown statement: said once per keyword.
        c_.unknown.emplace(key);
        event(Event::kUnknown, number, key.data(), key.data() + key.size());
    }
}

void ChunkParser::event(Event::Kind kind, std::uint32_t number, const char* b, const char* e) {
    if (exact_) {
        exact_->apply(kind, first_line_ + number, exact_->faces_ + c_.faces,
                      std::string_view(b, static_cast<size_t>(e - b)));
        return;
    }
    c_.events.push_back({kind, number, c_.faces, static_cast<std::uint32_t>(c_.pool.size()),
                         static_cast<std::uint32_t>(e - b)});
    c_.pool.append(b, e);
}

void ChunkParser::unusual(const char* b, const char* e, std::uint32_t number) {
    if (!exact_) throw Bail{};
    slow_line(std::string(b, e), number);
}

long long ChunkParser::slow_index(size_t line, const std::string& tok, std::uint64_t count,
                                  const char* what) const {
    long long i = 0;
    if (!text::parse_int(tok, i))
        exact_->fail(line, std::string("face ") + what + " index '" + tok + "' is not an integer");
    if (i == 0)
        exact_->fail(line, std::string("face ") + what + " index 0 (OBJ indices start at 1)");
    if (i < 0) {                                 // relative: -1 is the latest one defined
        if (i < -static_cast<long long>(count))  // (never negate i: it may be LLONG_MIN)
            exact_->fail(line, std::string("face ") + what + " index " + tok +
                                   " is out of range (only " + std::to_string(count) +
                                   " defined before this line)");
    }
    return resolve_index(i, static_cast<long long>(count));
}

void ChunkParser::slow_face(size_t line, const std::vector<std::string>& t) {
    if (t.size() < 4)
        exact_->fail(line, "a face needs at least 3 vertices, got " + std::to_string(t.size() - 1));
    const size_t mark = c_.refs.size();
    std::uint32_t count = 0;
    std::int64_t mv = c_.max_v, mvn = c_.max_vn, mvt = c_.max_vt;
    auto store = [](long long r) {
        return r >= 0 && r < kNoRef ? static_cast<std::uint32_t>(r) : kNoRef - 1;
    };
    for (size_t k = 1; k < t.size(); ++k) {
        const std::string& tok = t[k];
        if (tok[0] == '#') break;  // trailing comment
        // v | v/vt | v//vn | v/vt/vn
        std::vector<std::string> parts;
        size_t start = 0;
        for (;;) {
            size_t slash = tok.find('/', start);
            parts.push_back(
                tok.substr(start, slash == std::string::npos ? std::string::npos : slash - start));
            if (slash == std::string::npos) break;
            start = slash + 1;
        }
        if (parts.size() > 3) exact_->fail(line, "face vertex '" + tok + "' has more than 3 parts");
        const long long v = slow_index(line, parts[0], base_v_ + c_.positions.size(), "vertex");
        long long vn = -1, vt = -1;
        if (parts.size() == 2 && parts[1].empty())
            exact_->fail(line, "face vertex '" + tok + "' has an empty texture index");
        if (parts.size() >= 2 && !parts[1].empty())
            vt = slow_index(line, parts[1], base_vt_ + c_.texcoords.size(), "texture");
        if (parts.size() == 3) {
            if (parts[2].empty())
                exact_->fail(line, "face vertex '" + tok + "' has an empty normal index");
            vn = slow_index(line, parts[2], base_vn_ + c_.normals.size(), "normal");
        }
        mv = std::max<std::int64_t>(mv, v);
        mvn = std::max<std::int64_t>(mvn, vn);
        mvt = std::max<std::int64_t>(mvt, vt);
        c_.refs.push_back(store(v));
        c_.refs.push_back(vn < 0 ? kNoRef : store(vn));
        c_.refs.push_back(vt < 0 ? kNoRef : store(vt));
        ++count;
    }
    if (count < 3) {
        c_.refs.resize(mark);
        exact_->fail(line, "a face needs at least 3 vertices, got " + std::to_string(count));
    }
    c_.max_v = mv;
    c_.max_vn = mvn;
    c_.max_vt = mvt;
    add_faces(c_.runs, count, 1);
    ++c_.faces;
}

void ChunkParser::slow_line(const std::string& text, std::uint32_t number) {
    const size_t n = first_line_ + number;
    const std::vector<std::string> t = text::tokens(text);
    if (t.empty() || t[0][0] == '#') return;
    const std::string& key = t[0];
    auto count_numbers = [&]() {  // tokens after the keyword, up to a trailing comment
        size_t c = 0;
        while (1 + c < t.size() && t[1 + c][0] != '#') ++c;
        return c;
    };
    if (key == "v") {
        const size_t c = count_numbers();
        if (c < 3 || c > 7)
            exact_->fail(n, "v: expected 3 to 7 numbers (x y z [w] or x y z r g b), got " +
                                std::to_string(c));
        double p[3] = {0, 0, 0};
        for (size_t i = 0; i < c; ++i) {
            const double x = slow_number(n, "v", t[1 + i]);
            if (i < 3) p[i] = x;
        }
        c_.positions.push_back({p[0], p[1], p[2]});
        c_.position_line.push_back(number);
    } else if (key == "vn") {
        const size_t c = count_numbers();
        if (c != 3) exact_->fail(n, "vn: expected 3 numbers, got " + std::to_string(c));
        double d[3];
        for (size_t i = 0; i < 3; ++i) d[i] = slow_number(n, "vn", t[1 + i]);
        c_.normals.push_back({d[0], d[1], d[2]});
        c_.normal_line.push_back(number);
    } else if (key == "vt") {
        const size_t c = count_numbers();
        if (c < 1 || c > 3)
            exact_->fail(n, "vt: expected 1 to 3 numbers, got " + std::to_string(c));
        double d[2] = {0.0, 0.0};
        for (size_t i = 0; i < c; ++i) {
            const double x = slow_number(n, "vt", t[1 + i]);
            if (i < 2) d[i] = x;
        }
        c_.texcoords.push_back({d[0], d[1]});
    } else if (key == "f" || key == "fo") {
        slow_face(n, t);
    }
    // (Every other statement is the fast path's: it never finds one unusual.)
}

void ObjReader::read(Appender* stream) {
    stream_ = stream;
    streaming_ = stream != nullptr;
    text::FileReader file(path_, "OBJ file");
    const int threads = resolve_threads(static_cast<int>(env_size("CLSHADE_LOAD_THREADS", 0)));
    const size_t chunk_bytes =
        std::max<size_t>(1, env_size("CLSHADE_LOAD_CHUNK_BYTES", kChunkBytes));
    size_t window = chunk_bytes * kWindowChunks;
    // Two windows: the next one is read while this one is parsed.
    MappedBytes buffers[2];
    buffers[0] = MappedBytes(window);
    // Two sets of chunks: one window's faces go to stream_ while the next window is parsed.
    std::vector<Chunk> sets[2] = {std::vector<Chunk>(kWindowChunks),
                                  std::vector<Chunk>(kWindowChunks)};
    std::vector<Chunk>* walk = nullptr;  // the last merged window's, not streamed yet
    size_t walk_count = 0;
    int set = 0;
    const std::uint64_t size = file.size();
    file_size_ = size;
    std::uint64_t offset = 0;
    int current = 0;
    size_t want = static_cast<size_t>(std::min<std::uint64_t>(window, size));
    size_t got = file.read(0, buffers[0].data(), want);
    while (offset < size && got > 0) {  // (nothing read: the file shrank since it was opened)
        const bool last = got < want || offset + got >= size;
        const char* lo = buffers[current].data();
        const char* hi = lo + got;
        const char* usable = last ? hi : text::last_line_start(lo, hi);
        if (usable == lo) {  // one line longer than the window: larger ones
            // ...unless what has no line end is binary (a 2 GB file of zeros must fail here, not
            // after reading it whole) or longer than any OBJ line (kMaxLineBytes).
            size_t nl = 0;
            const size_t at = text::find_binary(lo, got, nl);
            if (at < got)
                text::throw_binary(path_, 1 + newlines_ + nl, static_cast<unsigned char>(lo[at]),
                                   offset + at);
            if (window >= kMaxLineBytes)
                throw InputError(path_, "line " + std::to_string(1 + newlines_),
                                 "a line longer than " + std::to_string(kMaxLineBytes >> 20) +
                                     " MiB (at offset " + std::to_string(offset) +
                                     "): not an OBJ file");
            window *= 2;
            buffers[0] = MappedBytes(window);
            buffers[1] = MappedBytes();
            current = 0;
            want = static_cast<size_t>(std::min<std::uint64_t>(window, size - offset));
            got = file.read(offset, buffers[0].data(), want);
            continue;
        }
        std::vector<Chunk>& chunks = sets[set];
        size_t count = 0;
        for (const char* b = lo; b < usable; ++count) {
            const char* e =
                (count + 1 == kWindowChunks || static_cast<size_t>(usable - b) <= chunk_bytes)
                    ? usable
                    : text::next_line_start(lo, b + chunk_bytes, usable);
            Chunk& c = chunks[count];
            c.begin = b;
            c.end = e;
            c.offset = offset + static_cast<std::uint64_t>(b - lo);
            b = e;
        }
        const std::uint64_t next = offset + static_cast<std::uint64_t>(usable - lo);
        const size_t next_want = static_cast<size_t>(std::min<std::uint64_t>(window, size - next));
        size_t next_got = 0;
        parse_window(chunks, count, threads, [&] {
            if (walk) stream_window(*walk, walk_count);
            if (next_want == 0) return;
            MappedBytes& other = buffers[1 - current];
            if (other.size() != window) other = MappedBytes(window);
            next_got = file.read(next, other.data(), next_want);
        });
        size_t merged = 0;
        for (size_t k = 0; k < count; ++k) {
            Chunk& c = chunks[k];
            if (c.binary_at < c.size())  // before any other error, wherever that was
                text::throw_binary(path_, 1 + newlines_ + c.newlines,
                                   static_cast<unsigned char>(c.begin[c.binary_at]),
                                   c.offset + c.binary_at);
            newlines_ += c.newlines;
            if (pending_) continue;
            try {
                merge(c);
                merged = k + 1;
            } catch (const InputError&) {
                pending_ = std::current_exception();
            }
        }
        if (!pending_) copy_window(chunks, merged, threads);
        walk = pending_ ? nullptr : &chunks;
        walk_count = merged;
        set = 1 - set;
        offset = next;
        want = next_want;
        got = next_got;
        current = 1 - current;
    }
    if (walk && !pending_) stream_window(*walk, walk_count);
    for (std::vector<Chunk>& chunks : sets) chunks.clear();
    buffers[0] = MappedBytes();
    buffers[1] = MappedBytes();
    if (pending_) std::rethrow_exception(pending_);

    // Forward references are legal OBJ; positive indices are checked against the final counts.
    for (const ChunkInfo& c : chunks_)
        if (c.max_v >= static_cast<std::int64_t>(nv_) ||
            c.max_vn >= static_cast<std::int64_t>(nvn_) ||
            c.max_vt >= static_cast<std::int64_t>(nvt_))
            name_forward_reference(file, c);
    if (faces_ == 0) throw InputError(path_, "", "the OBJ holds no faces (nothing to render)");
    slot_material_ = resolve_materials();
    if (append_error_) std::rethrow_exception(append_error_);  // placing comes after reading
}

// Scans and parses the window's chunks on all threads; the first also runs `prefetch` (reading
// the next window) before it takes its share.
template <typename Prefetch>
void ObjReader::parse_window(std::vector<Chunk>& chunks, size_t count, int threads,
                             Prefetch&& prefetch) {
    const bool parse = !pending_;  // after an error only binary content can still matter
    std::atomic<size_t> next{0};
    parallel_run(std::max(1, std::min(threads, static_cast<int>(count))), [&](int t) {
        if (t == 0) prefetch();
        for (size_t k = next++; k < count; k = next++) {
            Chunk& c = chunks[k];
            c.clear_results();
            c.binary_at = text::find_binary(c.begin, c.size(), c.newlines);
            if (c.binary_at < c.size() || !parse) continue;
            try {
                ChunkParser(c, nullptr).run();
            } catch (const Bail&) {
                c.bailed = true;
            }
        }
    });
}

void ObjReader::merge(Chunk& c) {
    const size_t first_line = next_line_;
    if (!c.bailed) {  // relative indices that reach back before the chunk: are they in the file?
        for (const Fixup& f : c.fixups) {
            const std::uint64_t before = f.slot % kRefs == 0   ? nv_
                                         : f.slot % kRefs == 1 ? nvn_
                                                               : nvt_;
            if (static_cast<std::int64_t>(before) + f.local < 0) c.bailed = true;
        }
    }
    if (c.bailed) {
        // Again, exactly: applies its events as it goes, throws its first error.
        c.clear_results();
        ChunkParser(c, this).run();
    } else {
        for (const Event& ev : c.events)
            apply(ev.kind, first_line + ev.line, faces_ + ev.face,
                  std::string_view(c.pool.data() + ev.text, ev.length));
    }
    commit(c, first_line);
    next_line_ += c.lines;
}

// Takes the chunk into the counts; copy_window moves its data.
void ObjReader::commit(Chunk& c, size_t first_line) {
    if (nv_ + c.positions.size() > kMaxCount)
        fail(first_line + c.position_line[static_cast<size_t>(kMaxCount - nv_)],
             "more than " + std::to_string(kMaxCount) + " vertices (the limit of 32-bit indices)");
    if (nvn_ + c.normals.size() > kMaxCount)
        fail(first_line + c.normal_line[static_cast<size_t>(kMaxCount - nvn_)],
             "more than " + std::to_string(kMaxCount) + " normals (the limit of 32-bit indices)");
    if (nvt_ + c.texcoords.size() > kMaxCount)
        fail(first_line, "more than " + std::to_string(kMaxCount) +
                             " texture coordinates (the limit of 32-bit indices)");
    chunks_.push_back({c.offset, c.size(), first_line, nv_, nvn_, c.max_v, c.max_vn, c.max_vt});
    c.base_v = nv_;
    c.base_vn = nvn_;
    c.base_vt = nvt_;
    nv_ += c.positions.size();
    nvn_ += c.normals.size();
    nvt_ += c.texcoords.size();
    faces_ += c.faces;
    // Its faces go straight to the scene if all they name is known once it is merged.
    c.streamed = streaming_ && c.max_v < static_cast<std::int64_t>(nv_) &&
                 c.max_vn < static_cast<std::int64_t>(nvn_) &&
                 c.max_vt < static_cast<std::int64_t>(nvt_);
    streaming_ = c.streamed;
    if (!c.streamed) {
        c.base_refs = refs_count_;
        refs_count_ += c.refs.size();
        for (const Run& r : c.runs) add_faces(runs_, r.corners, r.faces);
    }
}

// The merged chunks' data into the file's arrays, each chunk on whichever thread is free.
void ObjReader::copy_window(std::vector<Chunk>& chunks, size_t count, int threads) {
    if (count == 0) return;
    positions_.grow(nv_);
    position_line_.grow(nv_);
    normals_.grow(nvn_);
    normal_line_.grow(nvn_);
    texcoords_.grow(nvt_);
    refs_.grow(refs_count_);
    size_t bytes = 0;
    for (size_t k = 0; k < count; ++k) bytes += chunks[k].size();
    if (bytes < kChunkBytes) threads = 1;  // not worth a thread
    std::atomic<size_t> next{0};
    parallel_run(std::max(1, std::min(threads, static_cast<int>(count))), [&](int) {
        for (size_t k = next++; k < count; k = next++) {
            Chunk& c = chunks[k];
            for (const Fixup& f : c.fixups) {
                const std::uint64_t base = f.slot % kRefs == 0   ? c.base_v
                                           : f.slot % kRefs == 1 ? c.base_vn
                                                                 : c.base_vt;
                c.refs[f.slot] =
                    static_cast<std::uint32_t>(static_cast<std::int64_t>(base) + f.local);
            }
            positions_.write(c.base_v, c.positions.data(), c.positions.size());
            position_line_.write(c.base_v, c.position_line.data(), c.position_line.size());
            normals_.write(c.base_vn, c.normals.data(), c.normals.size());
            normal_line_.write(c.base_vn, c.normal_line.data(), c.normal_line.size());
            texcoords_.write(c.base_vt, c.texcoords.data(), c.texcoords.size());
            if (!c.streamed) refs_.write(c.base_refs, c.refs.data(), c.refs.size());
        }
    });
}

// The window's streamed chunks into stream_ (on one thread, while the next window is parsed).
void ObjReader::stream_window(std::vector<Chunk>& chunks, size_t count) {
    if (!stream_ || append_error_) return;
    if (!reserved_) {
        // Room in the scene for what the rest of the file holds at the densest chunk's rate of
        // triangles per byte (too much costs nothing until it is written).
        double rate = 0.0, triangles = 0.0;
        std::uint64_t end = 0;
        for (size_t k = 0; k < count && chunks[k].streamed; ++k) {
            double t = 0.0;
            for (const Run& r : chunks[k].runs) t += double(r.faces) * (r.corners - 2.0);
            triangles += t;
            rate = std::max(rate, t / double(std::max<size_t>(chunks[k].size(), 1)));
            end = chunks[k].offset + chunks[k].size();
        }
        if (triangles > 0) {
            stream_->reserve(static_cast<size_t>(triangles + rate * double(file_size_ - end)) + 64,
                             nv_, nvn_, nvt_);
            reserved_ = true;
        }
    }
    try {
        stream_->track(nv_, nvn_, nvt_);
        auto place = [&](const ObjFile::Tri& t) { stream_->triangle(*this, t); };
        for (size_t k = 0; k < count && chunks[k].streamed; ++k) {
            const Chunk& c = chunks[k];
            size_t ref = 0;
            for (const Run& r : c.runs) {
                for (std::uint64_t j = 0; j < r.faces; ++j) {
                    face(
                        r.corners, [&](size_t i) { return c.refs[ref + i]; }, false, place);
                    ref += kRefs * size_t(r.corners);
                }
            }
        }
    } catch (const InputError&) {
        append_error_ = std::current_exception();
        streaming_ = false;
    }
}

void ObjReader::set_slot(std::uint64_t face, int slot) {
    if (!changes_.empty() && changes_.back().face == face) {
        changes_.back().slot = slot;
    } else if ((changes_.empty() ? -1 : changes_.back().slot) != slot) {
        changes_.push_back({face, slot});
    }
}

void ObjReader::apply(Event::Kind kind, size_t line, std::uint64_t face, std::string_view text) {
    switch (kind) {
        case Event::kUsemtl: {
            // `usemtl ` with no name selects the unnamed material (Blender's `newmtl `), and
            // like any name the default material when no library defines it.
            const std::string name(text);
            auto it = material_slot_.find(name);
            if (it == material_slot_.end()) {
                it = material_slot_.emplace(name, static_cast<int>(material_names_.size())).first;
                material_names_.push_back(name);
            }
            set_slot(face, it->second);
            return;
        }
        case Event::kMtllib:
            load_mtllib(line, std::string(text));
            return;
        case Event::kUnknown: {
            const std::string key(text);
            if (ignored_keywords_.insert(key).second) {
                std::string shown = key.size() > 32 ? key.substr(0, 32) + "..." : key;
                warn(line, "'" + shown + "' statements are not supported and are ignored");
            }
            return;
        }
    }
}

void ObjReader::load_mtllib(size_t line, const std::string& rest) {
    if (rest.empty()) {
        warn(line, "mtllib without a file name is ignored");
        return;
    }
    // Several libraries may share one line; a single name with spaces is taken whole if it exists.
    std::vector<std::string> names;
    std::error_code ec;
    if (rest.find_first_of(" \t") != std::string::npos) {
        const fs::path whole = folder_ / rest;
        dependencies_.push_back(whole.lexically_normal().string());  // its existence decides
        if (fs::is_regular_file(whole, ec)) names.push_back(rest);
    }
    if (names.empty()) names = text::tokens(rest);
    for (const std::string& name : names) {
        const std::string resolved =
            (fs::path(name).is_absolute() ? fs::path(name) : folder_ / name)
                .lexically_normal()
                .string();
        if (!loaded_mtl_.insert(resolved).second) continue;
        dependencies_.push_back(resolved);
        if (!fs::is_regular_file(resolved, ec)) {
            warn(line, "material library '" + name + "' not found (looked for " + resolved +
                           "); its materials fall back to the default material");
            missing_mtl_ = true;
            continue;
        }
        std::shared_ptr<const MtlFile> mtl =
            read_mtl_ ? read_mtl_(resolved) : std::make_shared<const MtlFile>(parse_mtl(resolved));
        for (const std::string& w : mtl->warnings) push_warning(w);
        for (const Material& m : mtl->materials) {
            if (defined_.count(m.name)) continue;  // the first library to define a name wins
            defined_[m.name] = materials_.size();
            materials_.push_back(m);
        }
    }
}

// The first face of a chunk that names a `v`, `vn` or `vt` past the file's counts (the chunk is
// known to hold one): read again from the file, since its window is gone.
void ObjReader::name_forward_reference(const text::FileReader& file, const ChunkInfo& chunk) const {
    std::string bytes(static_cast<size_t>(chunk.size), '\0');
    bytes.resize(file.read(chunk.offset, bytes.data(), bytes.size()));
    const char* p = bytes.data();
    if (chunk.offset == 0 && bytes.compare(0, 3, "\xEF\xBB\xBF") == 0) p += 3;
    text::LineWalker walker(p, bytes.data() + bytes.size());
    const char *b, *e;
    size_t number;
    auto positive = [](const std::string& tok, std::uint64_t& r) {
        long long i = 0;
        if (!text::parse_int(tok, i) || i <= 0)
            return false;  // relative ones were resolved in range
        r = static_cast<std::uint64_t>(i) - 1;
        return true;
    };
    while (walker.next(b, e, number)) {
        const std::vector<std::string> t = text::tokens(std::string(b, e));
        if (t.empty() || (t[0] != "f" && t[0] != "fo")) continue;
        const size_t line = chunk.first_line + number;
        for (size_t k = 1; k < t.size() && t[k][0] != '#'; ++k) {
            std::vector<std::string> parts;
            size_t start = 0;
            for (;;) {
                const size_t slash = t[k].find('/', start);
                parts.push_back(t[k].substr(
                    start, slash == std::string::npos ? std::string::npos : slash - start));
                if (slash == std::string::npos) break;
                start = slash + 1;
            }
            std::uint64_t r = 0;
            if (positive(parts[0], r) && r >= nv_)
                fail(line, "face vertex index " + std::to_string(r + 1) +
                               " is out of range (the file has " + std::to_string(nv_) +
                               " vertices)");
            if (parts.size() == 3 && positive(parts[2], r) && r >= nvn_)
                fail(line, "face normal index " + std::to_string(r + 1) +
                               " is out of range (the file has " + std::to_string(nvn_) +
                               " normals)");
            if (parts.size() >= 2 && positive(parts[1], r) && r >= nvt_)
                fail(line, "face texture index " + std::to_string(r + 1) +
                               " is out of range (the file has " + std::to_string(nvt_) +
                               " texture coordinates)");
        }
    }
    throw InputError(path_, "", "the OBJ file changed while it was being read");
}

// slot (a `usemtl` name) -> index into materials_, or ObjFile::kNone for the default.
std::vector<size_t> ObjReader::resolve_materials() {
    std::vector<size_t> local(material_names_.size(), ObjFile::kNone);
    for (size_t s = 0; s < material_names_.size(); ++s) {
        auto it = defined_.find(material_names_[s]);
        if (it != defined_.end()) {
            local[s] = it->second;
        } else if (!missing_mtl_) {
            // With a library missing, its one warning already explains the default material.
            warn(material_names_[s].empty()
                     ? std::string(
                           "usemtl without a name, and no unnamed material (newmtl without a "
                           "name) in the material libraries: the default material is used")
                     : "material '" + material_names_[s] +
                           "' (usemtl) is defined by no material library; the default material is "
                           "used");
        }
    }
    return local;
}

size_t ObjReader::line_of(std::uint64_t i, bool normal) const {
    // The last chunk that starts at or before element i holds it.
    auto it = std::upper_bound(chunks_.begin(), chunks_.end(), i,
                               [normal](std::uint64_t x, const ChunkInfo& c) {
                                   return x < (normal ? c.base_vn : c.base_v);
                               });
    --it;
    return it->first_line + (normal ? normal_line_[i] : position_line_[i]);
}

// One face (n corners, ref(3k) its k-th `v`, ref(3k + 1) its `vn`, ref(3k + 2) its `vt`, or
// kNoRef) as triangles.
// Ear clipping in object space: an affine map keeps which corners form ears, so the triangles
// are the same wherever the mesh is placed.
template <typename Ref, typename F>
void ObjReader::face(size_t n, Ref&& ref, bool resolved, F&& emit) {
    while (walk_change_ < changes_.size() && changes_[walk_change_].face <= walk_face_)
        walk_slot_ = changes_[walk_change_++].slot;
    ObjFile::Tri t;
    const size_t slot = static_cast<size_t>(walk_slot_);
    t.material = walk_slot_ < 0 ? ObjFile::kNone : resolved ? slot_material_[slot] : slot;
    t.flat = false;  // some corner of the face has no `vn`
    for (size_t k = 0; k < n; ++k) t.flat |= ref(kRefs * k + 1) == kNoRef;
    auto corner = [&](int c, size_t k) {
        t.v[c] = ref(kRefs * k);
        const std::uint32_t vn = ref(kRefs * k + 1), vt = ref(kRefs * k + 2);
        t.vn[c] = vn == kNoRef ? ObjFile::kNone : vn;
        t.vt[c] = vt == kNoRef ? ObjFile::kNone : vt;
    };
    if (n == 3) {
        corner(0, 0);
        corner(1, 1);
        corner(2, 2);
        emit(t);
    } else {
        polygon_.clear();
        for (size_t k = 0; k < n; ++k) polygon_.push_back(position(ref(kRefs * k)));
        for (const auto& tri : triangulate_polygon(polygon_)) {
            for (int c = 0; c < 3; ++c) corner(c, tri[static_cast<size_t>(c)]);
            emit(t);
        }
    }
    ++walk_face_;
}

template <typename F>
void ObjReader::for_each_triangle(F&& emit, bool resolved) {
    size_t ref = 0;
    for (const Run& run : runs_) {
        for (std::uint64_t j = 0; j < run.faces; ++j) {
            face(
                run.corners, [&](size_t i) { return refs_[ref + i]; }, resolved, emit);
            ref += kRefs * size_t(run.corners);
            refs_.release_below(ref);
        }
    }
}

// What Appender reads of an ObjFile (ObjReader has the same members).
struct ObjFileView {
    const ObjFile& obj;
    const glm::dvec3& position(size_t i) const { return obj.positions[i]; }
    const glm::dvec3& normal(size_t i) const { return obj.normals[i]; }
    const glm::dvec2& texcoord(size_t i) const { return obj.texcoords[i]; }
    size_t position_line(size_t i) const { return obj.position_lines[i]; }
    size_t normal_line(size_t i) const { return obj.normal_lines[i]; }
};

// The scene's sizes before an append, to put it back as it was when the append fails.
struct SceneMark {
    explicit SceneMark(const Scene& scene)
        : materials(scene.materials.size()),
          positions(scene.positions.size()),
          normals(scene.normals.size()),
          texcoords(scene.texcoords.size()),
          triangles(scene.triangles.size()),
          warnings(scene.warnings.size()),
          mesh_count(scene.mesh_count),
          bounds(scene.bounds) {}
    void restore(Scene& scene) const {
        scene.materials.resize(materials);
        scene.positions.resize(positions);
        scene.normals.resize(normals);
        scene.texcoords.resize(texcoords);
        scene.triangles.resize(triangles);
        scene.warnings.resize(warnings);
        scene.mesh_count = mesh_count;
        scene.bounds = bounds;
    }
    size_t materials, positions, normals, texcoords, triangles, warnings;
    int mesh_count;
    Bounds bounds;
};

}  // namespace

ObjFile parse_obj(const std::string& obj_path, const MtlReader& read_mtl) {
    ObjReader r(obj_path, read_mtl);
    r.read();
    ObjFile obj;
    obj.path = obj_path;
    obj.positions.reserve(r.position_count());
    obj.position_lines.reserve(r.position_count());
    for (size_t i = 0; i < r.position_count(); ++i) {
        obj.positions.push_back(r.position(i));
        obj.position_lines.push_back(r.position_line(i));
    }
    obj.normals.reserve(r.normal_count());
    obj.normal_lines.reserve(r.normal_count());
    for (size_t i = 0; i < r.normal_count(); ++i) {
        obj.normals.push_back(r.normal(i));
        obj.normal_lines.push_back(r.normal_line(i));
    }
    obj.texcoords.reserve(r.texcoord_count());
    for (size_t i = 0; i < r.texcoord_count(); ++i) obj.texcoords.push_back(r.texcoord(i));
    obj.triangles.reserve(r.triangle_bound());
    r.for_each_triangle([&](const ObjFile::Tri& t) { obj.triangles.push_back(t); }, true);
    obj.materials = r.materials();
    obj.warnings = r.warnings();
    obj.dependencies = std::move(r.dependencies());
    return obj;
}

size_t append_obj(Scene& scene, const ObjFile& obj, const glm::dmat4& transform) {
    const SceneMark mark(scene);  // all or nothing
    try {
        Appender app(scene, obj.path, transform);
        app.reserve(obj.triangles.size(), obj.positions.size(), obj.normals.size(),
                    obj.texcoords.size());
        app.track(obj.positions.size(), obj.normals.size(), obj.texcoords.size());
        const ObjFileView view{obj};
        for (const ObjFile::Tri& t : obj.triangles) app.triangle(view, t);
        return app.finish(obj.materials, obj.warnings, nullptr);
    } catch (...) {
        mark.restore(scene);
        throw;
    }
}

size_t load_obj_into(Scene& scene, const std::string& obj_path, const glm::dmat4& transform) {
    // parse_obj + append_obj without the ObjFile in between: the faces go into the scene while
    // the file is read (the same Appender, the same values in the same order), and the ones that
    // could not (after a forward reference) at the end. A third of the memory, and the placing
    // overlaps the parsing.
    const SceneMark mark(scene);  // all or nothing
    try {
        ObjReader r(obj_path, {});
        std::unique_ptr<Appender> app;
        if (!Appender::singular(transform))
            app = std::make_unique<Appender>(scene, obj_path, transform);
        r.read(app.get());
        if (!app) app = std::make_unique<Appender>(scene, obj_path, transform);  // throws: singular
        app->reserve(r.triangle_bound(), 0, 0);
        app->track(r.position_count(), r.normal_count(), r.texcoord_count());
        r.for_each_triangle([&](const ObjFile::Tri& t) { app->triangle(r, t); }, false);
        return app->finish(r.materials(), r.warnings(), &r.slot_material());
    } catch (...) {
        mark.restore(scene);
        throw;
    }
}

}  // namespace clshade
