#include "host/cl_runtime.h"

#include <chrono>

#include "host/kernel_sources.h"

namespace clshade {

std::string cl_status_name(cl_int s) {
    switch (s) {
#define CLS_CASE(x) \
    case x:         \
        return #x;
        CLS_CASE(CL_SUCCESS) CLS_CASE(CL_DEVICE_NOT_FOUND) CLS_CASE(CL_DEVICE_NOT_AVAILABLE)
        CLS_CASE(CL_COMPILER_NOT_AVAILABLE) CLS_CASE(CL_MEM_OBJECT_ALLOCATION_FAILURE)
        CLS_CASE(CL_OUT_OF_RESOURCES) CLS_CASE(CL_OUT_OF_HOST_MEMORY)
        CLS_CASE(CL_BUILD_PROGRAM_FAILURE) CLS_CASE(CL_INVALID_VALUE)
        CLS_CASE(CL_INVALID_DEVICE) CLS_CASE(CL_INVALID_CONTEXT) CLS_CASE(CL_INVALID_COMMAND_QUEUE)
        CLS_CASE(CL_INVALID_MEM_OBJECT) CLS_CASE(CL_INVALID_BINARY) CLS_CASE(CL_INVALID_BUILD_OPTIONS)
        CLS_CASE(CL_INVALID_PROGRAM) CLS_CASE(CL_INVALID_PROGRAM_EXECUTABLE)
        CLS_CASE(CL_INVALID_KERNEL_NAME) CLS_CASE(CL_INVALID_KERNEL) CLS_CASE(CL_INVALID_ARG_INDEX)
        CLS_CASE(CL_INVALID_ARG_VALUE) CLS_CASE(CL_INVALID_ARG_SIZE)
        CLS_CASE(CL_INVALID_KERNEL_ARGS) CLS_CASE(CL_INVALID_WORK_DIMENSION)
        CLS_CASE(CL_INVALID_WORK_GROUP_SIZE) CLS_CASE(CL_INVALID_WORK_ITEM_SIZE)
        CLS_CASE(CL_INVALID_GLOBAL_OFFSET) CLS_CASE(CL_INVALID_EVENT_WAIT_LIST)
        CLS_CASE(CL_INVALID_OPERATION) CLS_CASE(CL_INVALID_BUFFER_SIZE)
        CLS_CASE(CL_INVALID_GLOBAL_WORK_SIZE) CLS_CASE(CL_INVALID_PLATFORM)
        CLS_CASE(CL_INVALID_DEVICE_TYPE)
#undef CLS_CASE
        case -1001:
            return "CL_PLATFORM_NOT_FOUND_KHR";
        default:
            return "CL_UNKNOWN_STATUS";
    }
}

ClError::ClError(const std::string& call, cl_int status, const std::string& detail)
    : std::runtime_error(call + " failed: " + cl_status_name(status) + " (" +
                         std::to_string(status) + ")" + (detail.empty() ? "" : ":\n" + detail)),
      status_(status) {}

static std::string device_type_name(cl_device_type t) {
    if (t & CL_DEVICE_TYPE_CPU) return "CPU";
    if (t & CL_DEVICE_TYPE_GPU) return "GPU";
    if (t & CL_DEVICE_TYPE_ACCELERATOR) return "accelerator";
    return "other";
}

std::vector<DeviceInfo> list_devices() {
    std::vector<DeviceInfo> out;
    std::vector<cl::Platform> platforms;
    try {
        cl::Platform::get(&platforms);
    } catch (const cl::Error&) {
        return out;  // no ICD or no platform: an empty list, reported by the caller
    }
    for (size_t p = 0; p < platforms.size(); ++p) {
        std::vector<cl::Device> devices;
        try {
            platforms[p].getDevices(CL_DEVICE_TYPE_ALL, &devices);
        } catch (const cl::Error&) {
            continue;  // a platform without devices
        }
        for (cl::Device& d : devices) {
            DeviceInfo info;
            info.index = static_cast<int>(out.size());
            info.platform_index = static_cast<int>(p);
            info.platform = platforms[p].getInfo<CL_PLATFORM_NAME>();
            info.name = d.getInfo<CL_DEVICE_NAME>();
            info.type = device_type_name(d.getInfo<CL_DEVICE_TYPE>());
            info.version = d.getInfo<CL_DEVICE_VERSION>();
            info.compute_units = d.getInfo<CL_DEVICE_MAX_COMPUTE_UNITS>();
            info.device = d;
            out.push_back(std::move(info));
        }
    }
    return out;
}

ClRuntime::ClRuntime(int device_index) {
    std::vector<DeviceInfo> devices = list_devices();
    if (devices.empty())
        throw NoDeviceError(
            "no OpenCL device found: install PoCL's CPU driver (apt-get install pocl-opencl-icd, "
            "see scripts/setup.sh) or another OpenCL driver");
    if (device_index >= static_cast<int>(devices.size()))
        throw NoDeviceError("--device " + std::to_string(device_index) + ": there are only " +
                            std::to_string(devices.size()) +
                            " OpenCL devices (see `clshade devices`)");
    if (device_index < 0) {
        device_index = 0;
        for (const DeviceInfo& d : devices)
            if (d.type == "CPU") { device_index = d.index; break; }
    }
    info_ = devices[static_cast<size_t>(device_index)];
    try {
        context_ = cl::Context(info_.device);
        queue_ = cl::CommandQueue(context_, info_.device);
    } catch (const cl::Error& e) {
        throw ClError(e.what(), e.err(), "creating a context on " + info_.name);
    }
}

cl::Program& ClRuntime::program(const std::vector<std::string>& files, const std::string& options) {
    std::string key = options;
    for (const std::string& f : files) key += "|" + f;
    if (auto it = programs_.find(key); it != programs_.end()) return it->second;

    auto start = std::chrono::steady_clock::now();
    cl::Program::Sources sources;
    for (const std::string& f : files) sources.push_back(kernel_source(f) + "\n");
    cl::Program program;
    try {
        program = cl::Program(context_, sources);
    } catch (const cl::Error& e) {
        throw ClError(e.what(), e.err());
    }
    try {
        program.build({info_.device}, options.c_str());
    } catch (const cl::Error& e) {
        std::string log;
        try {
            log = program.getBuildInfo<CL_PROGRAM_BUILD_LOG>(info_.device);
        } catch (const cl::Error&) {
            log = "(no build log)";
        }
        throw ClError("clBuildProgram", e.err(),
                      "build log for " + info_.name + " (options: " + options + "):\n" + log);
    }
    build_ms_ += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
                     .count();
    return programs_.emplace(key, std::move(program)).first->second;
}

}  // namespace clshade
