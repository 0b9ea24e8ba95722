// clshade — the in-memory scene, as the loaders produce it and everything downstream reads it.
//
// Data flow: loaders (OBJ/MTL, scene JSON) -> Scene (world space, float) -> host (raster ->
// visibility buffer -> OpenCL dispatch) and, independently, reference/ (double precision).
// Geometry is flattened into world space once, at load: every mesh's transform is applied here
// so the rasterizer, the kernels and the reference all read the same float positions.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "loaders/lights/light.h"

namespace clshade {

struct Texture;  // loaders/texture.h

// One texture map of a material (SPEC §3.6): the file and its MTL options. Parsed by
// loaders/mtl_loader.cpp; `texture` is set by the scene loader once the image is loaded.
struct TextureMap {
    std::string path;        // resolved against the MTL file's folder; empty: no map
    glm::vec2 scale{1.0f};   // -s u v (w is dropped): (u, v) -> scale·(u, v) + offset
    glm::vec2 offset{0.0f};  // -o u v
    bool clamp = false;      // -clamp on: clamp to the edge texels instead of repeat
    float bm = 1.0f;         // -bm (bump maps): the height scale
    size_t line = 0;         // its MTL statement's line (messages name it)
    std::string mtl;         // the MTL file that names it
    int texture = -1;        // index into Scene::textures; -1: none (not loaded)
    bool present() const { return texture >= 0; }
};
inline bool operator==(const TextureMap& a, const TextureMap& b) {
    return a.path == b.path && a.scale == b.scale && a.offset == b.offset && a.clamp == b.clamp &&
           a.bm == b.bm && a.line == b.line && a.mtl == b.mtl && a.texture == b.texture;
}

// A Wavefront MTL material (SPEC §3.1 defaults when a face has none).
struct Material {
    std::string name = "(default)";
    glm::vec3 Ka{0.0f};
    glm::vec3 Kd{0.8f};
    glm::vec3 Ks{0.0f};
    glm::vec3 Ke{0.0f};
    float Ns = 1.0f;
    float d = 1.0f;  // dissolve (1 = opaque); Tr = 1 - d. With map_d: the alpha cut-out's d.
    int illum = 2;
    // Texture maps (SPEC §3.6): map_Ka, map_Kd, map_Ks multiply Ka, Kd, Ks; map_Ns multiplies Ns;
    // map_d is the alpha cut-out; bump (map_Bump) a height map; norm a tangent-space normal map.
    TextureMap map_Ka, map_Kd, map_Ks, map_Ns, map_d, map_bump, map_norm;
    // Problems with this material's maps that a `--strict` load turns into errors (unsupported
    // options): file, place ("line N") and what, in file order. (A plain load has already warned.)
    struct Problem {
        std::string file, place, what;
    };
    std::vector<Problem> texture_problems;
};

// How texture maps are filtered (SPEC §3.6, docs/textures.md).
enum class TextureFilter : int { Trilinear = 0, Anisotropic = 1 };

struct Camera {
    glm::vec3 position{0, 1, 4};
    glm::vec3 look_at{0, 0, 0};
    glm::vec3 up{0, 1, 0};
    float fov_y_deg = 40.0f;
    int width = 640;
    int height = 480;
};

enum class SpecularModel : int { BlinnPhong = 0, Phong = 1 };

// SPEC §3.7 "light_culling": clustered (per-work-item light lists, docs/design.md "Light
// culling") or off (every pixel visits every light). The image is the same either way.
enum class LightCulling : int { Clustered = 0, Off = 1 };

// A triangle of the flattened scene. Vertex and normal indices point into Scene::positions and
// Scene::normals; a face without `vn` has normal[0] == kNoNormal and shades with its geometric
// normal (SPEC §3.1).
struct Triangle {
    static constexpr std::uint32_t kNoNormal = 0xFFFFFFFFu;
    static constexpr std::uint32_t kNoTexcoord = 0xFFFFFFFFu;
    std::uint32_t vertex[3];
    std::uint32_t normal[3];
    std::uint32_t material;  // index into Scene::materials
    // Into Scene::texcoords; all three kNoTexcoord for a face without `vt` at every corner.
    std::uint32_t texcoord[3] = {kNoTexcoord, kNoTexcoord, kNoTexcoord};
    bool textured() const { return texcoord[0] != kNoTexcoord; }
};

struct Bounds {
    glm::vec3 min{0.0f};
    glm::vec3 max{0.0f};
    bool empty = true;
    void extend(const glm::vec3& p) {
        if (empty) {
            min = max = p;
            empty = false;
            return;
        }
        min = glm::min(min, p);
        max = glm::max(max, p);
    }
};

struct Scene {
    std::string path;  // the file it was loaded from
    Camera camera;
    std::vector<glm::vec3> positions;  // world space
    std::vector<glm::vec3> normals;    // world space, normalised
    std::vector<glm::vec2> texcoords;  // `vt` u, v as written (SPEC §3.6)
    std::vector<Triangle> triangles;
    std::vector<Material> materials;  // materials[0] is always the default material
    std::vector<Light> lights;
    // The images the materials' maps name (TextureMap::texture), each loaded once with its MIP
    // pyramid: shared data of the kernels and the reference.
    std::vector<std::shared_ptr<const Texture>> textures;
    TextureFilter texture_filter = TextureFilter::Trilinear;
    glm::vec3 ambient{0.0f};
    glm::vec3 background{0.0f};
    SpecularModel specular = SpecularModel::BlinnPhong;
    LightCulling light_culling = LightCulling::Clustered;
    // SPEC §3.7 "light_cutoff" E (0 = off). The loader has already given every point and spot
    // light without a range the range sqrt(max(I) / E); this is what the file said.
    double light_cutoff = 0.0;
    int mesh_count = 0;
    Bounds bounds;
    std::vector<std::string> warnings;  // every warning met while loading, in order
};

}  // namespace clshade
