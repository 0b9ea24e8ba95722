// clshade — mathematical constants, once for the whole tree (host, loaders, reference, tests).
#pragma once

namespace clshade {

constexpr double kPi = 3.14159265358979323846;
constexpr float kPiF = 3.14159265358979323846f;

constexpr double radians(double degrees) { return degrees * (kPi / 180.0); }

}  // namespace clshade
