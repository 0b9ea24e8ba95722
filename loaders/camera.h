// clshade — the pinhole camera of SPEC §1, as the host uses it (rasterizer, kernel launch).
// The reference (reference/) derives its own rays from Camera in double precision.
#pragma once

#include "loaders/scene.h"

namespace clshade {

// An orthonormal camera frame. The ray of pixel (x, y) has direction
//   normalize(forward + ((x+0.5)/W*2-1) * tan_half_x * right + (1-(y+0.5)/H*2) * tan_half_y * up)
struct CameraFrame {
    glm::dvec3 eye, forward, right, up;
    double tan_half_x, tan_half_y;
    int width, height;

    glm::dvec3 ray_direction(double px, double py) const {  // px, py: image coordinates
        double sx = (px / width * 2.0 - 1.0) * tan_half_x;
        double sy = (1.0 - py / height * 2.0) * tan_half_y;
        return glm::normalize(forward + sx * right + sy * up);
    }
};

inline CameraFrame make_camera_frame(const Camera& c) {
    CameraFrame f;
    f.eye = glm::dvec3(c.position);
    f.forward = glm::normalize(glm::dvec3(c.look_at) - f.eye);
    glm::dvec3 up_hint = glm::dvec3(c.up);
    f.right = glm::cross(f.forward, up_hint);
    if (glm::length(f.right) < 1e-12) {  // up parallel to the view: +Z, or +X when viewing along Z
        up_hint = std::abs(f.forward.z) < 0.9 ? glm::dvec3(0, 0, 1) : glm::dvec3(1, 0, 0);
        f.right = glm::cross(f.forward, up_hint);
    }
    f.right = glm::normalize(f.right);
    f.up = glm::cross(f.right, f.forward);
    f.width = c.width;
    f.height = c.height;
    f.tan_half_y = std::tan(glm::radians(static_cast<double>(c.fov_y_deg)) * 0.5);
    f.tan_half_x = f.tan_half_y * static_cast<double>(c.width) / static_cast<double>(c.height);
    return f;
}

}  // namespace clshade
