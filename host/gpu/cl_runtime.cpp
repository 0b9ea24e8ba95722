#include "host/gpu/cl_runtime.h"

#include "common/files.h"
#include "common/timer.h"

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "host/gpu/kernel_sources.h"

namespace clshade {

std::string cl_status_name(cl_int s) {
    switch (s) {
#define CLS_CASE(x) \
    case x:         \
        return #x
        CLS_CASE(CL_SUCCESS);
        CLS_CASE(CL_DEVICE_NOT_FOUND);
        CLS_CASE(CL_DEVICE_NOT_AVAILABLE);
        CLS_CASE(CL_COMPILER_NOT_AVAILABLE);
        CLS_CASE(CL_MEM_OBJECT_ALLOCATION_FAILURE);
        CLS_CASE(CL_OUT_OF_RESOURCES);
        CLS_CASE(CL_OUT_OF_HOST_MEMORY);
        CLS_CASE(CL_BUILD_PROGRAM_FAILURE);
        CLS_CASE(CL_INVALID_VALUE);
        CLS_CASE(CL_INVALID_DEVICE);
        CLS_CASE(CL_INVALID_CONTEXT);
        CLS_CASE(CL_INVALID_COMMAND_QUEUE);
        CLS_CASE(CL_INVALID_MEM_OBJECT);
        CLS_CASE(CL_INVALID_BINARY);
        CLS_CASE(CL_INVALID_BUILD_OPTIONS);
        CLS_CASE(CL_INVALID_PROGRAM);
        CLS_CASE(CL_INVALID_PROGRAM_EXECUTABLE);
        CLS_CASE(CL_INVALID_KERNEL_NAME);
        CLS_CASE(CL_INVALID_KERNEL);
        CLS_CASE(CL_INVALID_ARG_INDEX);
        CLS_CASE(CL_INVALID_ARG_VALUE);
        CLS_CASE(CL_INVALID_ARG_SIZE);
        CLS_CASE(CL_INVALID_KERNEL_ARGS);
        CLS_CASE(CL_INVALID_WORK_DIMENSION);
        CLS_CASE(CL_INVALID_WORK_GROUP_SIZE);
        CLS_CASE(CL_INVALID_WORK_ITEM_SIZE);
        CLS_CASE(CL_INVALID_GLOBAL_OFFSET);
        CLS_CASE(CL_INVALID_EVENT_WAIT_LIST);
        CLS_CASE(CL_INVALID_OPERATION);
        CLS_CASE(CL_INVALID_BUFFER_SIZE);
        CLS_CASE(CL_INVALID_GLOBAL_WORK_SIZE);
        CLS_CASE(CL_INVALID_PLATFORM);
        CLS_CASE(CL_INVALID_DEVICE_TYPE);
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
            if (d.type == "CPU") {
                device_index = d.index;
                break;
            }
    }
    info_ = devices[static_cast<size_t>(device_index)];
    try {
        context_ = cl::Context(info_.device);
        queue_ = cl::CommandQueue(context_, info_.device);
    } catch (const cl::Error& e) {
        throw ClError(e.what(), e.err(), "creating a context on " + info_.name);
    }
}

// --- program-binary cache ------------------------------------------------------------------
// A built program is stored as its CL_PROGRAM_BINARIES under
//   $CLSHADE_CACHE_DIR, else $XDG_CACHE_HOME/clshade, else $HOME/.cache/clshade
// in a file named by a 128-bit hash of everything that decides the binary: the sources, the
// build options, the platform and device names and versions, the driver version. A later run
// (another process) loads it with clCreateProgramWithBinary and skips the compiler front end.
// Files are written to a unique temporary name and renamed into place (readers see a whole file
// or none); each carries a magic line, its length and a checksum, and anything that does not
// check out, or that the driver refuses, is ignored and rebuilt from source. CLSHADE_CACHE_DIR
// set to "off" disables the cache.
namespace {

constexpr char kCacheMagic[] = "clshade-program-binary 1\n";

std::uint64_t fnv1a(const std::string& data, std::uint64_t h) {
    for (unsigned char c : data) {
        h ^= c;
        h *= 0x100000001b3ull;
    }
    return h;
}

std::string hex128(const std::string& data) {
    char buf[33];
    std::snprintf(
        buf, sizeof buf, "%016llx%016llx",
        static_cast<unsigned long long>(fnv1a(data, 0xcbf29ce484222325ull)),
        static_cast<unsigned long long>(fnv1a(data, 0x84222325cbf29ce4ull ^ data.size())));
    return buf;
}

std::filesystem::path program_cache_dir() {
    if (const char* d = std::getenv("CLSHADE_CACHE_DIR"); d && *d) {
        if (std::string(d) == "off") return {};
        return d;
    }
    if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x)
        return std::filesystem::path(x) / "clshade";
    if (const char* h = std::getenv("HOME"); h && *h)
        return std::filesystem::path(h) / ".cache" / "clshade";
    return {};
}

// The cached binary, or empty when there is none or it does not check out.
std::string read_cached_binary(const std::filesystem::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) return {};
    std::ostringstream all;
    all << in.rdbuf();
    const std::string data = all.str();
    const size_t head = sizeof kCacheMagic - 1;
    if (data.size() < head + 16 || data.compare(0, head, kCacheMagic) != 0) return {};
    std::uint64_t size = 0, sum = 0;
    std::memcpy(&size, data.data() + head, 8);
    std::memcpy(&sum, data.data() + head + 8, 8);
    if (size != data.size() - head - 16) return {};
    std::string binary = data.substr(head + 16);
    if (fnv1a(binary, 0xcbf29ce484222325ull) != sum) return {};
    return binary;
}

void write_cached_binary(const std::filesystem::path& file, const std::string& binary) {
    std::error_code ec;
    std::filesystem::create_directories(file.parent_path(), ec);
    if (ec) return;  // the cache is an optimisation: an unwritable folder just means no cache
    std::uint64_t size = binary.size(), sum = fnv1a(binary, 0xcbf29ce484222325ull);
    std::string data(kCacheMagic, sizeof kCacheMagic - 1);
    data.append(reinterpret_cast<const char*>(&size), 8);
    data.append(reinterpret_cast<const char*>(&sum), 8);
    data += binary;
    try {
        write_file_atomically(file.string(), data);  // whole file or none
    } catch (const std::exception&) {
        // as above: a cache that cannot be written is no cache, not an error
    }
}

}  // namespace

cl::Program& ClRuntime::program(const std::vector<std::string>& files, const std::string& options) {
    std::string key = options;
    for (const std::string& f : files) key += "|" + f;
    if (auto it = programs_.find(key); it != programs_.end()) return it->second;

    const Stopwatch start;
    std::vector<std::string> texts;
    for (const std::string& f : files) texts.push_back(kernel_source(f) + "\n");

    // Everything the binary depends on, for the cache key.
    std::filesystem::path cache_file;
    if (std::filesystem::path dir = program_cache_dir(); !dir.empty()) {
        std::string id = std::string(kCacheMagic) + options + '\0';
        try {
            cl::Platform platform(info_.device.getInfo<CL_DEVICE_PLATFORM>());
            id += platform.getInfo<CL_PLATFORM_NAME>() + '\0' +
                  platform.getInfo<CL_PLATFORM_VERSION>() + '\0' + info_.name + '\0' +
                  info_.version + '\0' + info_.device.getInfo<CL_DRIVER_VERSION>() + '\0';
            for (const std::string& t : texts) id += std::to_string(t.size()) + ':' + t;
            cache_file = dir / (hex128(id) + ".clbin");
        } catch (const cl::Error&) {
            cache_file.clear();  // no identity, no cache
        }
    }

    cl::Program program;
    bool built = false;
    if (!cache_file.empty()) {
        std::string binary = read_cached_binary(cache_file);
        if (!binary.empty()) {
            try {
                cl::Program::Binaries binaries{
                    std::vector<unsigned char>(binary.begin(), binary.end())};
                program = cl::Program(context_, {info_.device}, binaries);
                program.build({info_.device}, options.c_str());
                built = true;
                ++cache_hits_;
            } catch (const cl::Error&) {
                built = false;  // refused or stale: rebuild from source below and overwrite it
            }
        }
    }
    if (!built) {
        cl::Program::Sources sources(texts.begin(), texts.end());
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
        if (!cache_file.empty()) {
            try {
                std::vector<std::vector<unsigned char>> bins =
                    program.getInfo<CL_PROGRAM_BINARIES>();
                if (bins.size() == 1 && !bins[0].empty())
                    write_cached_binary(cache_file, std::string(bins[0].begin(), bins[0].end()));
            } catch (const cl::Error&) {
                // a driver that cannot return binaries simply gets no cache
            }
        }
    }
    build_ms_ += start.ms();
    return programs_.emplace(key, std::move(program)).first->second;
}

}  // namespace clshade
