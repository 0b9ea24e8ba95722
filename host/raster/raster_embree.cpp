// clshade — the Embree 3 cross-check caster. See raster_embree.h.
#include "host/raster/raster_embree.h"

#include "common/timer.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace clshade {
namespace {

void check(RTCDevice device, const char* what) {
    RTCError err = rtcGetDeviceError(device);
    if (err != RTC_ERROR_NONE) {
        throw std::runtime_error(std::string("Embree error ") +
                                 std::to_string(static_cast<int>(err)) + " in " + what);
    }
}

constexpr int kBlock = 4;  // 4x4 pixels = one 16-ray packet

}  // namespace

EmbreeCaster::EmbreeCaster(const Scene& scene) {
    const Stopwatch start;
    device_ = rtcNewDevice(nullptr);
    if (!device_) throw std::runtime_error("Embree: rtcNewDevice failed");
    scene_ = rtcNewScene(device_);
    check(device_, "rtcNewScene");
    const std::size_t nv = scene.positions.size(), nt = scene.triangles.size();
    if (nt > 0 && nv > 0) {
        RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
        // rtcSetNewGeometryBuffer pads the buffer as Embree's SIMD loads need.
        auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
            geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv));
        auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
            geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), nt));
        check(device_, "rtcSetNewGeometryBuffer");
        for (std::size_t i = 0; i < nv; ++i) {
            vertices[3 * i + 0] = scene.positions[i].x;
            vertices[3 * i + 1] = scene.positions[i].y;
            vertices[3 * i + 2] = scene.positions[i].z;
        }
        for (std::size_t i = 0; i < nt; ++i) {
            for (int k = 0; k < 3; ++k) {
                std::uint32_t v = scene.triangles[i].vertex[k];
                // An out-of-range index would read past the buffer: make the triangle degenerate.
                indices[3 * i + k] = v < nv ? v : 0u;
            }
        }
        rtcCommitGeometry(geom);
        rtcAttachGeometryByID(scene_, geom, 0);  // geomID 0: primID is the Scene triangle index
        rtcReleaseGeometry(geom);
    }
    rtcCommitScene(scene_);
    check(device_, "rtcCommitScene");
    build_ms_ = start.ms();
}

EmbreeCaster::~EmbreeCaster() {
    if (scene_) rtcReleaseScene(scene_);
    if (device_) rtcReleaseDevice(device_);
}

VisibilityBuffer EmbreeCaster::trace(const CameraFrame& frame, int threads) const {
    VisibilityBuffer vb;
    vb.width = std::max(frame.width, 0);
    vb.height = std::max(frame.height, 0);
    vb.prim.assign(static_cast<std::size_t>(vb.width) * vb.height, VisibilityBuffer::kMiss);
    if (vb.prim.empty()) return vb;
    if (threads <= 0) threads = std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
    const int W = vb.width, H = vb.height;
    const int bands = (H + kBlock - 1) / kBlock;  // one band = a row of 4x4 blocks
    std::atomic<int> next_band{0};
    const float ox = static_cast<float>(frame.eye.x), oy = static_cast<float>(frame.eye.y),
                oz = static_cast<float>(frame.eye.z);

    auto worker = [&] {
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
        alignas(64) RTCRayHit16 rh;
        alignas(64) int valid[16];
        for (;;) {
            int band = next_band.fetch_add(1, std::memory_order_relaxed);
            if (band >= bands) break;
            int y0 = band * kBlock;
            for (int x0 = 0; x0 < W; x0 += kBlock) {
                for (int lane = 0; lane < 16; ++lane) {
                    int x = x0 + (lane & 3), y = y0 + (lane >> 2);
                    bool inside = x < W && y < H;
                    valid[lane] = inside ? -1 : 0;
                    glm::dvec3 d =
                        frame.ray_direction(std::min(x, W - 1) + 0.5, std::min(y, H - 1) + 0.5);
                    rh.ray.org_x[lane] = ox;
                    rh.ray.org_y[lane] = oy;
                    rh.ray.org_z[lane] = oz;
                    rh.ray.dir_x[lane] = static_cast<float>(d.x);
                    rh.ray.dir_y[lane] = static_cast<float>(d.y);
                    rh.ray.dir_z[lane] = static_cast<float>(d.z);
                    rh.ray.tnear[lane] = 0.0f;
                    rh.ray.tfar[lane] = std::numeric_limits<float>::infinity();
                    rh.ray.time[lane] = 0.0f;
                    rh.ray.mask[lane] = 0xFFFFFFFFu;
                    rh.ray.id[lane] = static_cast<unsigned>(lane);
                    rh.ray.flags[lane] = 0;
                    rh.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
                    rh.hit.primID[lane] = RTC_INVALID_GEOMETRY_ID;
                    rh.hit.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
                }
                rtcIntersect16(valid, scene_, &context, &rh);
                for (int lane = 0; lane < 16; ++lane) {
                    if (!valid[lane] || rh.hit.geomID[lane] == RTC_INVALID_GEOMETRY_ID) continue;
                    int x = x0 + (lane & 3), y = y0 + (lane >> 2);
                    vb.prim[static_cast<std::size_t>(y) * W + x] = rh.hit.primID[lane];
                }
            }
        }
    };
    std::vector<std::thread> pool;
    for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
    worker();
    for (auto& th : pool) th.join();
    return vb;
}

}  // namespace clshade
