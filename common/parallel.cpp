#include "common/parallel.h"

#include <algorithm>

namespace clshade {

int resolve_threads(int requested) {
    if (requested > 0) return std::min(requested, 256);
    return std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
}

}  // namespace clshade
