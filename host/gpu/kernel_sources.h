// clshade — the OpenCL C sources, embedded at build time (cmake/embed_kernels.cmake).
// Setting CLSHADE_KERNEL_DIR to a folder (normally kernels/) loads them from disk instead, for
// quick kernel edits without a rebuild.
#pragma once

#include <string>
#include <vector>

namespace clshade {

struct EmbeddedKernelFile {
    const char* name;    // file name in kernels/, e.g. "shade.cl"
    const char* source;  // its text
};

const std::vector<EmbeddedKernelFile>& embedded_kernel_files();

// The text of kernels/<name>: from CLSHADE_KERNEL_DIR when set, else the embedded copy.
// Throws std::runtime_error naming the file when it is neither.
std::string kernel_source(const std::string& name);

}  // namespace clshade
