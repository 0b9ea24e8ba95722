// clshade — the OpenCL runtime: device choice, context and queue, program builds.
// RAII through the Khronos C++ bindings (CL/opencl.hpp); every failing call surfaces as a
// ClError that carries the call and its status; a build failure carries the build log.
#pragma once

#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <CL/opencl.hpp>

namespace clshade {

// An OpenCL call failed. what(): "<call> failed: CL_<NAME> (<status>)[: detail]".
class ClError : public std::runtime_error {
public:
    ClError(const std::string& call, cl_int status, const std::string& detail = {});
    cl_int status() const { return status_; }

private:
    cl_int status_;
};

// No usable OpenCL device (no ICD, no platform, or --device out of range). The CLI exits 2.
class NoDeviceError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

std::string cl_status_name(cl_int status);

struct DeviceInfo {
    int index;  // the number `--device` takes
    int platform_index;
    std::string platform;
    std::string name;
    std::string type;     // "CPU", "GPU", "accelerator", …
    std::string version;  // CL_DEVICE_VERSION
    cl_uint compute_units;
    cl::Device device;
};

// Every device of every platform, in platform order. Empty when there is none.
std::vector<DeviceInfo> list_devices();

class ClRuntime {
public:
    // device_index < 0: the first CPU device (PoCL's), else the first device of any kind.
    explicit ClRuntime(int device_index = -1);

    const DeviceInfo& device() const { return info_; }
    cl::Context& context() { return context_; }
    cl::CommandQueue& queue() { return queue_; }
    bool is_cpu() const {
        return (info_.device.getInfo<CL_DEVICE_TYPE>() & CL_DEVICE_TYPE_CPU) != 0;
    }

    // Builds (once per runtime) the program made of the given kernels/ files, in order, with
    // `options`. Later calls with the same files and options return the same program. Built
    // programs are cached on disk across runs (CL_PROGRAM_BINARIES, keyed by a hash of sources,
    // options and device; see cl_runtime.cpp): $CLSHADE_CACHE_DIR, else
    // $XDG_CACHE_HOME/clshade, else ~/.cache/clshade; CLSHADE_CACHE_DIR=off disables it.
    cl::Program& program(const std::vector<std::string>& files, const std::string& options);

    // Milliseconds spent in program builds so far.
    double build_ms() const { return build_ms_; }
    // Programs loaded from the on-disk binary cache instead of built from source.
    int cache_hits() const { return cache_hits_; }

private:
    DeviceInfo info_;
    cl::Context context_;
    cl::CommandQueue queue_;
    std::map<std::string, cl::Program> programs_;
    double build_ms_ = 0;
    int cache_hits_ = 0;
};

}  // namespace clshade
