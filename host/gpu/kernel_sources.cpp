#include "host/gpu/kernel_sources.h"

#include <cstdlib>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace clshade {

std::string kernel_source(const std::string& name) {
    if (const char* dir = std::getenv("CLSHADE_KERNEL_DIR"); dir && *dir) {
        std::string path = std::string(dir) + "/" + name;
        std::ifstream in(path, std::ios::binary);
        if (!in) throw std::runtime_error("CLSHADE_KERNEL_DIR: cannot read " + path);
        std::ostringstream text;
        text << in.rdbuf();
        return text.str();
    }
    for (const EmbeddedKernelFile& f : embedded_kernel_files())
        if (name == f.name) return f.source;
    throw std::runtime_error("no embedded kernel source named " + name);
}

}  // namespace clshade
