// clshade — test and benchmark scenes built in code. See meshes.h.
#include "tests/support/meshes.h"
#include "common/math.h"
#include "loaders/texture.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <utility>

#include <glm/gtc/quaternion.hpp>

namespace clshade::meshes {
namespace {

// Appends one mesh's local vertices and faces to the scene, in world space.
class MeshBuilder {
public:
    MeshBuilder(Scene& scene, const glm::mat4& transform)
        : scene_(scene),
          transform_(transform),
          normal_matrix_(glm::transpose(glm::inverse(glm::mat3(transform)))),
          base_(static_cast<std::uint32_t>(scene.positions.size())),
          normal_base_(static_cast<std::uint32_t>(scene.normals.size())) {
        ensure_default_material(scene);
    }

    // Local position and normal (normal zero = none).
    std::uint32_t vertex(const glm::vec3& p, const glm::vec3& n) {
        scene_.positions.push_back(glm::vec3(transform_ * glm::vec4(p, 1.0f)));
        scene_.normals.push_back(glm::length(n) > 0.0f ? glm::normalize(normal_matrix_ * n)
                                                       : glm::vec3(0, 1, 0));
        return count_++;
    }

    // Local vertex indices; with_normals = false gives a face without `vn`.
    void triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c, bool with_normals = true) {
        Triangle t;
        t.vertex[0] = base_ + a;
        t.vertex[1] = base_ + b;
        t.vertex[2] = base_ + c;
        if (with_normals) {
            t.normal[0] = normal_base_ + a;
            t.normal[1] = normal_base_ + b;
            t.normal[2] = normal_base_ + c;
        } else {
            t.normal[0] = t.normal[1] = t.normal[2] = Triangle::kNoNormal;
        }
        t.material = 0;
        scene_.triangles.push_back(t);
    }

    ~MeshBuilder() {
        scene_.mesh_count += 1;
        for (std::uint32_t i = 0; i < count_; ++i)
            scene_.bounds.extend(scene_.positions[base_ + i]);
    }

private:
    Scene& scene_;
    glm::mat4 transform_;
    glm::mat3 normal_matrix_;
    std::uint32_t base_, normal_base_;
    std::uint32_t count_ = 0;
};

}  // namespace

void ensure_default_material(Scene& scene) {
    if (scene.materials.empty()) scene.materials.push_back(Material{});
}

void add_uv_sphere(Scene& scene, int target_triangles, const glm::mat4& transform) {
    // rings latitude bands, 2 * rings segments: 2 * segments * (rings - 1) triangles.
    int rings =
        std::max(2, static_cast<int>(std::lround((1.0 + std::sqrt(1.0 + target_triangles)) / 2.0)));
    int segments = std::max(3, 2 * rings);
    MeshBuilder mb(scene, transform);
    std::uint32_t north = mb.vertex({0, 1, 0}, {0, 1, 0});
    for (int r = 1; r < rings; ++r) {
        float theta = kPiF * static_cast<float>(r) / static_cast<float>(rings);
        for (int s = 0; s < segments; ++s) {
            float phi = 2.0f * kPiF * static_cast<float>(s) / static_cast<float>(segments);
            glm::vec3 p(std::sin(theta) * std::cos(phi), std::cos(theta),
                        std::sin(theta) * std::sin(phi));
            mb.vertex(p, p);
        }
    }
    std::uint32_t south = mb.vertex({0, -1, 0}, {0, -1, 0});
    auto ring_vertex = [&](int r, int s) {  // r in [1, rings-1]
        return static_cast<std::uint32_t>(1 + (r - 1) * segments + (s % segments));
    };
    for (int s = 0; s < segments; ++s) {
        mb.triangle(north, ring_vertex(1, s + 1), ring_vertex(1, s));
        mb.triangle(south, ring_vertex(rings - 1, s), ring_vertex(rings - 1, s + 1));
    }
    for (int r = 1; r + 1 < rings; ++r) {
        for (int s = 0; s < segments; ++s) {
            std::uint32_t a = ring_vertex(r, s), b = ring_vertex(r, s + 1);
            std::uint32_t c = ring_vertex(r + 1, s), d = ring_vertex(r + 1, s + 1);
            mb.triangle(a, b, d);
            mb.triangle(a, d, c);
        }
    }
}

void add_icosphere(Scene& scene, int subdivisions, const glm::mat4& transform) {
    const float t = (1.0f + std::sqrt(5.0f)) / 2.0f;
    std::vector<glm::vec3> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                                {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                                {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
    for (auto& p : v) p = glm::normalize(p);
    std::vector<glm::uvec3> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
    for (int level = 0; level < subdivisions; ++level) {
        std::map<std::pair<unsigned, unsigned>, unsigned> mid;
        auto midpoint = [&](unsigned a, unsigned b) {
            auto key = std::minmax(a, b);
            auto it = mid.find(key);
            if (it != mid.end()) return it->second;
            v.push_back(glm::normalize(v[a] + v[b]));
            unsigned idx = static_cast<unsigned>(v.size() - 1);
            mid.emplace(key, idx);
            return idx;
        };
        std::vector<glm::uvec3> next;
        next.reserve(f.size() * 4);
        for (const auto& tri : f) {
            unsigned ab = midpoint(tri.x, tri.y), bc = midpoint(tri.y, tri.z),
                     ca = midpoint(tri.z, tri.x);
            next.push_back({tri.x, ab, ca});
            next.push_back({tri.y, bc, ab});
            next.push_back({tri.z, ca, bc});
            next.push_back({ab, bc, ca});
        }
        f.swap(next);
    }
    MeshBuilder mb(scene, transform);
    for (const auto& p : v) mb.vertex(p, p);
    for (const auto& tri : f) mb.triangle(tri.x, tri.y, tri.z);
}

void add_torus(Scene& scene, int target_triangles, float major, float minor,
               const glm::mat4& transform) {
    double ratio = std::max(1.0, static_cast<double>(major) / static_cast<double>(minor));
    int nv =
        std::max(3, static_cast<int>(std::lround(std::sqrt(target_triangles / (2.0 * ratio)))));
    int nu = std::max(3, static_cast<int>(std::lround(target_triangles / (2.0 * nv))));
    MeshBuilder mb(scene, transform);
    for (int i = 0; i < nu; ++i) {
        float u = 2.0f * kPiF * static_cast<float>(i) / static_cast<float>(nu);
        glm::vec3 centre(major * std::cos(u), 0.0f, major * std::sin(u));
        for (int j = 0; j < nv; ++j) {
            float w = 2.0f * kPiF * static_cast<float>(j) / static_cast<float>(nv);
            glm::vec3 n(std::cos(w) * std::cos(u), std::sin(w), std::cos(w) * std::sin(u));
            mb.vertex(centre + minor * n, n);
        }
    }
    auto idx = [&](int i, int j) { return static_cast<std::uint32_t>((i % nu) * nv + (j % nv)); };
    for (int i = 0; i < nu; ++i) {
        for (int j = 0; j < nv; ++j) {
            mb.triangle(idx(i, j), idx(i, j + 1), idx(i + 1, j + 1));
            mb.triangle(idx(i, j), idx(i + 1, j + 1), idx(i + 1, j));
        }
    }
}

void add_cube(Scene& scene, const glm::mat4& transform) {
    MeshBuilder mb(scene, transform);
    for (int i = 0; i < 8; ++i) {
        mb.vertex({(i & 1) ? 1.0f : -1.0f, (i & 2) ? 1.0f : -1.0f, (i & 4) ? 1.0f : -1.0f},
                  glm::vec3(0.0f));
    }
    // Faces as quads (a, b, c, d) counter-clockwise seen from outside.
    const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                             {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& q : quads) {
        mb.triangle(q[0], q[1], q[2], false);
        mb.triangle(q[0], q[2], q[3], false);
    }
}

void add_grid(Scene& scene, int nx, int ny, const glm::vec3& origin, const glm::vec3& du,
              const glm::vec3& dv, bool diagonal_flip) {
    MeshBuilder mb(scene, glm::mat4(1.0f));
    glm::vec3 n = glm::cross(du, dv);
    for (int j = 0; j <= ny; ++j) {
        for (int i = 0; i <= nx; ++i) {
            mb.vertex(origin + du * (static_cast<float>(i) / static_cast<float>(nx)) +
                          dv * (static_cast<float>(j) / static_cast<float>(ny)),
                      n);
        }
    }
    auto idx = [&](int i, int j) { return static_cast<std::uint32_t>(j * (nx + 1) + i); };
    for (int j = 0; j < ny; ++j) {
        for (int i = 0; i < nx; ++i) {
            std::uint32_t a = idx(i, j), b = idx(i + 1, j), c = idx(i + 1, j + 1),
                          d = idx(i, j + 1);
            if (diagonal_flip && ((i + j) & 1)) {
                mb.triangle(a, b, d);
                mb.triangle(b, c, d);
            } else {
                mb.triangle(a, b, c);
                mb.triangle(a, c, d);
            }
        }
    }
}

void add_grid_target(Scene& scene, int target_triangles, const glm::mat4& transform) {
    int n = std::max(1, static_cast<int>(std::lround(std::sqrt(target_triangles / 2.0))));
    std::size_t first = scene.positions.size();
    add_grid(scene, n, n, {-1, 0, 1}, {2, 0, 0}, {0, 0, -2});
    glm::mat3 nm = glm::transpose(glm::inverse(glm::mat3(transform)));
    for (std::size_t i = first; i < scene.positions.size(); ++i) {
        scene.positions[i] = glm::vec3(transform * glm::vec4(scene.positions[i], 1.0f));
        scene.normals[i] = glm::normalize(nm * scene.normals[i]);
    }
    update_bounds(scene);
}

void update_bounds(Scene& scene) {
    scene.bounds = Bounds{};
    for (const auto& p : scene.positions) scene.bounds.extend(p);
}

void frame_camera(Scene& scene, int width, int height, float fov_y_deg, const glm::vec3& from_dir,
                  float fill) {
    update_bounds(scene);
    glm::vec3 centre(0.0f);
    float radius = 1.0f;
    if (!scene.bounds.empty) {
        centre = 0.5f * (scene.bounds.min + scene.bounds.max);
        radius = std::max(1e-6f, 0.5f * glm::length(scene.bounds.max - scene.bounds.min));
    }
    float half_angle = 0.5f * glm::radians(fov_y_deg) * fill;
    float distance = radius / std::sin(half_angle);
    scene.camera.position = centre + glm::normalize(from_dir) * distance;
    scene.camera.look_at = centre;
    scene.camera.up = {0, 1, 0};
    scene.camera.fov_y_deg = fov_y_deg;
    scene.camera.width = width;
    scene.camera.height = height;
}

glm::mat4 random_rotation(std::mt19937& rng) {
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    float u1 = u(rng), u2 = u(rng), u3 = u(rng);
    float a = std::sqrt(1.0f - u1), b = std::sqrt(u1);
    glm::quat q(a * std::sin(2 * kPiF * u2), a * std::cos(2 * kPiF * u2),
                b * std::sin(2 * kPiF * u3),
                b * std::cos(2 * kPiF * u3));  // glm::quat(w, x, y, z)
    return glm::mat4_cast(glm::normalize(q));
}

Scene make_sphere_scene(int target_triangles, int width, int height) {
    Scene scene;
    add_uv_sphere(scene, target_triangles);
    frame_camera(scene, width, height);
    return scene;
}

void add_quad(Scene& scene, const std::array<glm::vec3, 4>& c, std::uint32_t material,
              bool textured) {
    const auto v0 = static_cast<std::uint32_t>(scene.positions.size());
    const auto t0 = static_cast<std::uint32_t>(scene.texcoords.size());
    scene.positions.insert(scene.positions.end(), c.begin(), c.end());
    if (textured) scene.texcoords.insert(scene.texcoords.end(), {{0, 0}, {1, 0}, {1, 1}, {0, 1}});
    for (const auto& k : {std::array<std::uint32_t, 3>{0, 1, 2}, {0, 2, 3}}) {
        Triangle t{};
        for (int i = 0; i < 3; ++i) {
            t.vertex[i] = v0 + k[i];
            t.normal[i] = Triangle::kNoNormal;
            t.texcoord[i] = textured ? t0 + k[i] : Triangle::kNoTexcoord;
        }
        t.material = material;
        scene.triangles.push_back(t);
    }
}

std::uint32_t add_half_cut_material(Scene& scene, float d) {
    auto tex = std::make_shared<Texture>();
    tex->kind = TextureKind::Alpha;
    TextureLevel l;
    l.width = 64;
    l.height = 1;
    for (int x = 0; x < 64; ++x) {
        const float a = x < 32 ? 0.0f : 1.0f;
        l.rgba.insert(l.rgba.end(), {a, a, a, 1.0f});
    }
    tex->levels.push_back(l);
    while (tex->levels.back().width > 1) tex->levels.push_back(next_mip_level(tex->levels.back()));
    scene.textures.push_back(tex);
    Material cut;
    cut.name = "cut";
    cut.d = d;
    cut.map_d.path = "alpha";
    cut.map_d.texture = static_cast<int>(scene.textures.size() - 1);
    scene.materials.push_back(cut);
    return static_cast<std::uint32_t>(scene.materials.size() - 1);
}

}  // namespace clshade::meshes
