#include "host/app/camera_path.h"

#include <algorithm>
#include <cmath>

namespace clshade {

glm::dvec3 catmull_rom_centripetal(const glm::dvec3& p0, const glm::dvec3& p1, const glm::dvec3& p2,
                                   const glm::dvec3& p3, double u) {
    if (u <= 0.0) return p1;
    if (u >= 1.0) return p2;
    // Knot spacing |ΔP|^alpha with alpha = 1/2 (centripetal).
    const double d1 = std::sqrt(glm::length(p2 - p1));
    if (d1 == 0.0) return p1;  // p1 == p2: the segment is a single point
    // A coincident outer point (p0 == p1 or p2 == p3) makes its lerp constant whatever the knot
    // spacing, so any positive spacing is exact there; take the middle one.
    double d0 = std::sqrt(glm::length(p1 - p0));
    double d2 = std::sqrt(glm::length(p3 - p2));
    if (d0 == 0.0) d0 = d1;
    if (d2 == 0.0) d2 = d1;
    const double t0 = 0.0, t1 = d0, t2 = t1 + d1, t3 = t2 + d2;
    const double t = t1 + u * d1;
    auto lerp = [t](const glm::dvec3& a, const glm::dvec3& b, double ta, double tb) {
        return ((tb - t) * a + (t - ta) * b) / (tb - ta);
    };
    const glm::dvec3 a1 = lerp(p0, p1, t0, t1);
    const glm::dvec3 a2 = lerp(p1, p2, t1, t2);
    const glm::dvec3 a3 = lerp(p2, p3, t2, t3);
    const glm::dvec3 b1 = lerp(a1, a2, t0, t2);
    const glm::dvec3 b2 = lerp(a2, a3, t1, t3);
    return lerp(b1, b2, t1, t2);
}

CameraPose camera_at(const std::vector<CameraKey>& keys, double t) {
    const size_t n = keys.size();
    if (n == 1 || t <= keys.front().t) return {keys.front().position, keys.front().look_at};
    if (t >= keys.back().t) return {keys.back().position, keys.back().look_at};
    // The segment [keys[i].t, keys[i+1].t) holding t.
    size_t i = 0;
    while (i + 2 < n && keys[i + 1].t <= t) ++i;
    const double u = (t - keys[i].t) / (keys[i + 1].t - keys[i].t);
    auto point = [&](glm::dvec3 CameraKey::*member) {
        const glm::dvec3 p1 = keys[i].*member, p2 = keys[i + 1].*member;
        const glm::dvec3 p0 = i > 0 ? keys[i - 1].*member : 2.0 * p1 - p2;
        const glm::dvec3 p3 = i + 2 < n ? keys[i + 2].*member : 2.0 * p2 - p1;
        return catmull_rom_centripetal(p0, p1, p2, p3, u);
    };
    return {point(&CameraKey::position), point(&CameraKey::look_at)};
}

std::vector<double> frame_times(const std::vector<CameraKey>& keys, int count) {
    std::vector<double> times(static_cast<size_t>(std::max(count, 0)));
    const double a = keys.front().t, b = keys.back().t;
    for (int f = 0; f < count; ++f)
        times[static_cast<size_t>(f)] =
            count == 1 ? a : (f == count - 1 ? b : a + (b - a) * f / (count - 1));
    return times;
}

}  // namespace clshade
