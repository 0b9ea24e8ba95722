// clshade — wall-clock timing for the reports ("raster_ms", "kernel_ms", batch seconds). One
// clock (steady_clock) everywhere, so every number in a report is measured the same way.
#pragma once

#include <chrono>

namespace clshade {

class Stopwatch {
public:
    using Clock = std::chrono::steady_clock;
    Stopwatch() : start_(Clock::now()) {}
    void restart() { start_ = Clock::now(); }
    double ms() const {
        return std::chrono::duration<double, std::milli>(Clock::now() - start_).count();
    }
    double seconds() const { return ms() / 1000.0; }

private:
    Clock::time_point start_;
};

}  // namespace clshade
