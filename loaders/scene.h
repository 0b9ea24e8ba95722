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

// A Wavefront MTL material (SPEC §3.1 defaults when a face has none).
struct Material {
    std::string name = "(default)";
    glm::vec3 Ka{0.0f};
    glm::vec3 Kd{0.8f};
    glm::vec3 Ks{0.0f};
    glm::vec3 Ke{0.0f};
    float Ns = 1.0f;
    float d = 1.0f;  // dissolve (1 = opaque); Tr = 1 - d. Parsed and kept; not yet used in shading.
    int illum = 2;
    // Texture maps, resolved against the MTL file's folder (empty = none). Parsed and carried for
    // the textured-materials work; not yet sampled.
    std::string map_Kd, map_Ks, map_Ns, map_d, map_bump;
};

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
    std::uint32_t vertex[3];
    std::uint32_t normal[3];
    std::uint32_t material;  // index into Scene::materials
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
    std::vector<Triangle> triangles;
    std::vector<Material> materials;  // materials[0] is always the default material
    std::vector<Light> lights;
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
