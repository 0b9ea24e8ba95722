// clshade — camera paths for batch frames: keys at times t, interpolated smoothly between them.
//
// Position and look_at are interpolated independently with a centripetal Catmull-Rom spline
// (alpha = 1/2; Yuksel, Schaefer & Keyser, "Parameterization and applications of Catmull-Rom
// curves", 2011): it passes through every key, never forms cusps or self-intersections within a
// segment and overshoots less than the uniform form. The user's t only picks the segment and the
// fraction along it: a frame at a key's t is exactly that key. The ends are extended by
// reflection (P[-1] = 2 P[0] − P[1]), so a two-key path is a straight line.
#pragma once

#include <vector>

#include <glm/glm.hpp>

namespace clshade {

struct CameraKey {
    double t = 0;
    glm::dvec3 position{0.0}, look_at{0.0};
};

struct CameraPose {
    glm::dvec3 position{0.0}, look_at{0.0};
};

// The point at fraction u in [0, 1] of the centripetal Catmull-Rom segment from p1 to p2
// (Barry–Goldman pyramid). u = 0 gives p1 exactly, u = 1 gives p2 exactly.
glm::dvec3 catmull_rom_centripetal(const glm::dvec3& p0, const glm::dvec3& p1, const glm::dvec3& p2,
                                   const glm::dvec3& p3, double u);

// The pose at time t along `keys` (non-empty, t strictly increasing). t outside the keys' range
// is clamped to the first or last key.
CameraPose camera_at(const std::vector<CameraKey>& keys, double t);

// `count` (>= 1) evenly spaced times over [keys.front().t, keys.back().t]: the first frame is at
// the first key and, for count > 1, the last frame at the last key.
std::vector<double> frame_times(const std::vector<CameraKey>& keys, int count);

}  // namespace clshade
