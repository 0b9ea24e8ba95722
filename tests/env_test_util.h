// clshade — helpers for the environment-light tests: small lat-long images written with
// OpenImageIO, and SPEC §3.3's texel direction and solid angle restated for the checks.
#pragma once

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>
#include "common/math.h"

#include <OpenImageIO/imageio.h>
#include <glm/glm.hpp>

namespace clshade::env_testing {

// Writes linear float RGB (w·h·3, row 0 on top) as EXR, or 8-bit values as PNG (rgb8 non-empty).
inline void write_image(const std::string& path, int w, int h, const std::vector<float>& rgb,
                        const std::vector<unsigned char>& rgb8 = {}) {
    std::filesystem::create_directories(std::filesystem::path(path).parent_path());
    auto out = OIIO::ImageOutput::create(path);
    if (!out) throw std::runtime_error("cannot create " + path);
    const bool eight = !rgb8.empty();
    OIIO::ImageSpec spec(w, h, 3, eight ? OIIO::TypeDesc::UINT8 : OIIO::TypeDesc::FLOAT);
    if (!out->open(path, spec)) throw std::runtime_error("cannot open " + path);
    const bool ok = eight ? out->write_image(OIIO::TypeDesc::UINT8, rgb8.data())
                          : out->write_image(OIIO::TypeDesc::FLOAT, rgb.data());
    if (!ok || !out->close()) throw std::runtime_error("cannot write " + path);
}

inline std::vector<float> uniform(int w, int h, float v) {
    return std::vector<float>(static_cast<size_t>(w) * h * 3, v);
}

// A deterministic, non-negative map with a bright "sun" texel: every channel differs.
inline std::vector<float> varied(int w, int h) {
    std::vector<float> rgb(static_cast<size_t>(w) * h * 3);
    unsigned s = 12345u;
    for (float& v : rgb) {
        s = s * 1664525u + 1013904223u;
        v = static_cast<float>((s >> 8) & 0xFFFF) / 65535.0f * 2.0f;
    }
    const size_t sun = (static_cast<size_t>(h / 4) * w + w / 3) * 3;
    rgb[sun] = 400.0f, rgb[sun + 1] = 350.0f, rgb[sun + 2] = 300.0f;
    return rgb;
}

// SPEC §3.3, restated: ω and Δω of texel (i, j).
inline glm::dvec3 omega(int i, int j, int W, int H, double rotation_rad) {
    const double theta = kPi * (j + 0.5) / H;
    const double phi = 2 * kPi * ((i + 0.5) / W - 0.5) + rotation_rad;
    return {std::sin(theta) * std::sin(phi), std::cos(theta), -std::sin(theta) * std::cos(phi)};
}
inline double d_omega(int j, int W, int H) {
    return (2 * kPi / W) * (kPi / H) * std::sin(kPi * (j + 0.5) / H);
}

// Σ Δω·max(0, N·ω) over a W × H map: what a uniform environment of radiance 1 delivers.
inline double cosine_sum(const glm::dvec3& N, int W, int H) {
    double sum = 0;
    for (int j = 0; j < H; ++j)
        for (int i = 0; i < W; ++i)
            sum += d_omega(j, W, H) * std::max(0.0, glm::dot(N, omega(i, j, W, H, 0)));
    return sum;
}

// A UV sphere of radius r at the origin with vertex normals, one material "m" (Kd kd, Ks ks, Ns).
inline std::string sphere_obj(int rings, int segments, double r) {
    std::string s = "mtllib s.mtl\nusemtl m\n";
    for (int i = 0; i <= rings; ++i)
        for (int j = 0; j < segments; ++j) {
            const double th = kPi * i / rings, ph = 2 * kPi * j / segments;
            const glm::dvec3 n(std::sin(th) * std::cos(ph), std::cos(th),
                               std::sin(th) * std::sin(ph));
            s += "v " + std::to_string(r * n.x) + " " + std::to_string(r * n.y) + " " +
                 std::to_string(r * n.z) + "\n";
            s += "vn " + std::to_string(n.x) + " " + std::to_string(n.y) + " " +
                 std::to_string(n.z) + "\n";
        }
    auto f = [&](int a, int b, int c) {
        return "f " + std::to_string(a + 1) + "//" + std::to_string(a + 1) + " " +
               std::to_string(b + 1) + "//" + std::to_string(b + 1) + " " + std::to_string(c + 1) +
               "//" + std::to_string(c + 1) + "\n";
    };
    for (int i = 0; i < rings; ++i)
        for (int j = 0; j < segments; ++j) {
            const int a = i * segments + j, b = i * segments + (j + 1) % segments;
            if (i > 0) s += f(a, b, a + segments);
            if (i < rings - 1) s += f(b, b + segments, a + segments);
        }
    return s;
}

}  // namespace clshade::env_testing
