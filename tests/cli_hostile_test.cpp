// Hostile sizes and environments (issue 10, item 4; docs/limits.md): each request either works
// within the documented memory bound (the child's peak RSS, from wait4) or ends with one clear
// line and exit 2, never a crash, an out-of-memory kill or a partial file; an interrupted or
// stopped batch resumes with --skip-existing. The mounts (a read-only and a tiny tmpfs) need
// root; without it those tests skip and say so.
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "common/files.h"
#include "tests/support/process.h"

namespace clshade {
namespace {

namespace fs = std::filesystem;
using testing::TempDir;

const std::string kBin = CLSHADE_BINARY;
const std::string kBall = std::string(CLSHADE_TEST_DATA) + "/batch/ball.json";
const std::string kBallObj = std::string(CLSHADE_TEST_DATA) + "/batch/models/ball.obj";

struct Child {
    int status = -1;  // exit status, or 128 + the signal
    bool signalled = false;
    int signal = 0;
    double peak_mib = 0;
    std::string err;
};

// Starts argv with stdout to /dev/null and stderr to `err_file`; returns its pid.
pid_t spawn(const std::vector<std::string>& args, const std::string& err_file) {
    std::vector<char*> argv;
    for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    const pid_t pid = fork();
    if (pid == 0) {
        FILE* null = std::fopen("/dev/null", "w");
        FILE* err = std::fopen(err_file.c_str(), "w");
        if (null) dup2(fileno(null), 1);
        if (err) dup2(fileno(err), 2);
        execv(argv[0], argv.data());
        _exit(127);
    }
    return pid;
}

Child wait_child(pid_t pid, const std::string& err_file) {
    Child c;
    int status = 0;
    struct rusage ru {};
    wait4(pid, &status, 0, &ru);
    c.signalled = WIFSIGNALED(status);
    c.signal = c.signalled ? WTERMSIG(status) : 0;
    c.status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + c.signal;
    c.peak_mib = ru.ru_maxrss / 1024.0;
    c.err = testing::read_file(err_file);
    return c;
}

Child run(const std::vector<std::string>& args, const TempDir& dir) {
    const std::string err = dir.file("stderr.txt");
    return wait_child(spawn(args, err), err);
}

// What is left of clshade's temporaries under `dir`.
std::vector<std::string> temporaries(const std::string& dir) {
    std::vector<std::string> out;
    for (const auto& e : fs::recursive_directory_iterator(dir)) {
        long pid = 0;
        if (parse_temp_name(e.path().filename().string(), pid)) out.push_back(e.path().string());
    }
    return out;
}

// The ball scene with its camera turned away: every pixel is background, so a big frame costs
// its rasterization, its buffers and its encoding but no shading.
std::string away_scene(const TempDir& dir) {
    return dir.write("away.json", R"({"camera": {"position": [0, 1.5, 3.5], "look_at": [0, 1.5, 10],
        "width": 64, "height": 48}, "meshes": [{"obj": ")" +
                                      kBallObj + R"("}], "lights": [{"type": "point",
        "position": [2, 3, 2], "intensity": 20}]})");
}

// A frames job of `count` frames of the ball at w x h into f/frame_####.EXT.
std::string frames_manifest(const TempDir& dir, int count, int w, int h, const std::string& ext) {
    return dir.write("m.json", R"({"jobs": [{"scene": ")" + kBall +
                                   R"(", "output": "f/frame_####.)" + ext + R"(", "width": )" +
                                   std::to_string(w) + R"(, "height": )" + std::to_string(h) +
                                   R"(, "frames": {"count": )" + std::to_string(count) +
                                   R"(, "camera_path": [
          {"t": 0, "position": [0, 1.5, 3.5], "look_at": [0, 0.5, 0]},
          {"t": 1, "position": [3.5, 1.5, 0], "look_at": [0, 0.5, 0]}]}}]})");
}

std::string frame_name(int f, const std::string& ext) {
    char name[40];
    std::snprintf(name, sizeof name, "f/frame_%04d.%s", f, ext.c_str());
    return name;
}

// Mounts a tmpfs at `dir` with `options`; false (and the reason) when this process cannot.
bool mount_tmpfs(const std::string& dir, const std::string& options, std::string& why) {
    if (::geteuid() != 0) {
        why = "needs root to mount a tmpfs (run the suite as root, as CI does)";
        return false;
    }
    if (::mount("tmpfs", dir.c_str(), "tmpfs", 0, options.c_str()) != 0) {
        why = std::string("cannot mount a tmpfs here (") + std::strerror(errno) +
              "): a container without CAP_SYS_ADMIN";
        return false;
    }
    return true;
}

// Unmounts at the end of a test, whatever happens.
struct Unmount {
    std::string dir;
    ~Unmount() {
        if (!dir.empty()) ::umount2(dir.c_str(), MNT_DETACH);
    }
};

// ---- sizes -------------------------------------------------------------------------------------

TEST(Hostile, MoreThanSixtyFourMpixelsIsRefusedAtOnce) {
    TempDir dir;
    const Child c =
        run({kBin, "render", kBall, "-o", dir.file("x.png"), "--width", "8192", "--height", "8193"},
            dir);
    EXPECT_EQ(c.status, 2) << c.err;
    EXPECT_NE(c.err.find("8192 x 8193 is more than 64 Mpixels"), std::string::npos) << c.err;
    EXPECT_FALSE(testing::file_exists(dir.file("x.png")));
    if (testing::kMemoryBoundsApply) {
        EXPECT_LT(c.peak_mib, 300.0) << "refused before allocating the frame";
    }
}

TEST(Hostile, FrameMemoryGrowsByTheVisibilityBufferOnly) {
    CLSHADE_SKIP_WITHOUT_MEMORY_BOUNDS();
    // docs/limits.md: a render holds 4 bytes a pixel (the visibility buffer) plus what does not
    // grow with the frame (one band's buffers, the scene, OpenCL). 1 -> 8 Mpixels here; the
    // 64-Mpixel render (8192 x 8192) is the long command in docs/limits.md.
    TempDir dir;
    const std::string scene = away_scene(dir);
    const Child small =
        run({kBin, "render", scene, "-o", dir.file("s.exr"), "--width", "1024", "--height", "1024"},
            dir);
    const Child big =
        run({kBin, "render", scene, "-o", dir.file("b.exr"), "--width", "4096", "--height", "2048"},
            dir);
    ASSERT_EQ(small.status, 0) << small.err;
    ASSERT_EQ(big.status, 0) << big.err;
    const double extra_pixels = 4096.0 * 2048 - 1024.0 * 1024;
    const double bytes_per_pixel = (big.peak_mib - small.peak_mib) * 1048576.0 / extra_pixels;
    EXPECT_LT(bytes_per_pixel, 6.0)
        << small.peak_mib << " MiB at 1 Mpixel, " << big.peak_mib << " MiB at 8 Mpixels";
    EXPECT_TRUE(testing::file_exists(dir.file("b.exr")));
}

TEST(Hostile, HundredThousandLightsLoadAndRenderWithinTheirBound) {
    // A generated rig of 100 000 point lights (11 MB of JSON). The scene parser was quadratic in
    // the length of an array of objects (10 s to load this; a million lights never finished).
    TempDir dir;
    std::string lights;
    lights.reserve(12 << 20);
    for (unsigned i = 0; i < 100000; ++i) {  // a fixed scatter over [-3, 3] x [0.2, 3] x [-3, 3]
        char l[160];
        std::snprintf(l, sizeof l,
                      "%s{\"type\": \"point\", \"position\": [%.4f, %.4f, %.4f], \"intensity\": "
                      "0.01, \"range\": 0.5}",
                      i ? ",\n" : "", -3.0 + 6.0 * (i * 7919u % 1000u) / 1000.0,
                      0.2 + 2.8 * (i * 104729u % 997u) / 997.0,
                      -3.0 + 6.0 * (i * 15485863u % 991u) / 991.0);
        lights += l;
    }
    const std::string scene =
        dir.write("lights.json", R"({"camera": {"position": [0, 1.5, 3.5], "look_at": [0, 0.5, 0],
        "width": 64, "height": 48}, "meshes": [{"obj": ")" +
                                     kBallObj + R"("}], "lights": [)" + lights + "]}");
    const Child base =
        run({kBin, "render", kBall, "-o", dir.file("base.png"), "--width", "64", "--height", "48"},
            dir);
    const Child c = run({kBin, "render", scene, "-o", dir.file("lights.png")}, dir);
    ASSERT_EQ(base.status, 0) << base.err;
    ASSERT_EQ(c.status, 0) << c.err;
    const double per_light = (c.peak_mib - base.peak_mib) * 1048576.0 / 100000;
    if (testing::kMemoryBoundsApply) {
        EXPECT_LT(per_light, 1500.0)
            << base.peak_mib << " MiB with 2 lights, " << c.peak_mib << " MiB with 100 000";
    }
    const auto info = testing::run_command(kBin + " info --json '" + scene + "'");
    ASSERT_EQ(info.status, 0) << info.err;
    EXPECT_EQ(nlohmann::json::parse(info.out)["lights"].get<size_t>(), 100000u);
}

TEST(Hostile, ADuplicateKeyDeepInALongArrayStillNamesItsPath) {
    // The parser that replaced the quadratic one keeps the error's path.
    TempDir dir;
    std::string lights;
    for (int i = 0; i < 3000; ++i)
        lights += std::string(i ? "," : "") +
                  R"({"type": "point", "position": [0, 3, 0], "intensity": 1})";
    lights += R"(,{"type": "point", "position": [0, 3, 0], "intensity": 1, "intensity": 2})";
    const std::string scene =
        dir.write("dup.json", R"({"camera": {"position": [0, 1.5, 3.5], "look_at": [0, 0.5, 0]},
        "meshes": [{"obj": ")" + kBallObj +
                                  R"("}], "lights": [)" + lights + "]}");
    const auto r = testing::run_command(kBin + " info '" + scene + "'");
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.err.find("dup.json: lights[3000].intensity: duplicate key"), std::string::npos)
        << r.err;
}

TEST(Hostile, ASceneFileOverTheJsonCapIsRefusedUnread) {
    // docs/limits.md: at most 256 MiB of JSON (its document takes about 6 bytes a byte). A
    // sparse 300 MiB file: refused from its size, so nothing of it is read.
    TempDir dir;
    const std::string scene = dir.write("big.json", "{\"lights\": [");
    ASSERT_EQ(::truncate(scene.c_str(), 300LL << 20), 0);
    const Child c = run({kBin, "info", scene}, dir);
    EXPECT_EQ(c.status, 2) << c.err;
    EXPECT_NE(c.err.find("big.json: the scene file is 300 MiB; clshade reads at most 256 MiB of "
                         "JSON"),
              std::string::npos)
        << c.err;
    if (testing::kMemoryBoundsApply) {
        EXPECT_LT(c.peak_mib, 250.0) << "read the file before checking its size";
    }
}

TEST(Hostile, ATwoGigabyteObjOfZerosFailsAtOnceWithoutReadingItWhole) {
    // A sparse 2 GiB file: a valid start, then zeros (a disk image, a truncated download). The
    // reader grew its window to hold the "line" until the whole file was in memory (2.2 GB,
    // 38 s) before it reported the first NUL.
    TempDir dir;
    const std::string obj = dir.write("huge.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    ASSERT_EQ(::truncate(obj.c_str(), 2LL << 30), 0);
    const Child c = run({kBin, "info", obj}, dir);
    EXPECT_EQ(c.status, 2) << c.err;
    EXPECT_NE(c.err.find("huge.obj: line 5: binary (non-text) content: byte 0x00 at offset 32"),
              std::string::npos)
        << c.err;
    if (testing::kMemoryBoundsApply) {
        EXPECT_LT(c.peak_mib, 300.0) << "read far more than one window of the file";
    }
}

TEST(Hostile, ASixteenKEnvironmentIsRefusedBeforeItIsDecoded) {
    // 16384 x 8192 RGBE, run-length encoded (8.5 MB on disk, 1.5 GiB as float RGB): more than
    // the 8192 x 4096 texels clshade decodes. Refused from the header, with the way out.
    TempDir dir;
    const int w = 16384, h = 8192;
    std::string row = {2, 2, static_cast<char>(w >> 8), static_cast<char>(w & 255)};
    for (int comp = 0; comp < 4; ++comp)
        for (int n = w; n > 0; n -= 127) {
            row += static_cast<char>(128 + std::min(n, 127));
            row += static_cast<char>(128);
        }
    {
        std::ofstream f(dir.file("sky.hdr"), std::ios::binary);
        f << "#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y " << h << " +X " << w << "\n";
        for (int y = 0; y < h; ++y) f << row;
    }
    const std::string scene =
        dir.write("env.json", R"({"camera": {"position": [0, 1.5, 3.5], "look_at": [0, 0.5, 0],
        "width": 64, "height": 48}, "meshes": [{"obj": ")" +
                                  kBallObj + R"("}], "lights": [{"type": "environment",
        "image": "sky.hdr", "resolution": [64, 32]}]})");
    const Child c = run({kBin, "render", scene, "-o", dir.file("env.png")}, dir);
    EXPECT_EQ(c.status, 2) << c.err;
    EXPECT_NE(c.err.find("env.json: lights[0].image: the environment image"), std::string::npos)
        << c.err;
    EXPECT_NE(c.err.find("is 16384x8192, more than the 33554432 texels (8192x4096)"),
              std::string::npos)
        << c.err;
    EXPECT_NE(c.err.find("--resize 8192x4096"), std::string::npos) << c.err;
    EXPECT_FALSE(testing::file_exists(dir.file("env.png")));
    if (testing::kMemoryBoundsApply) {
        EXPECT_LT(c.peak_mib, 400.0) << "decoded the image before checking its size";
    }
}

// ---- environments ------------------------------------------------------------------------------

TEST(Hostile, AnOutputFolderThatIsNotWritableFailsBeforeAnyWork) {
    TempDir dir, work;
    const std::string ro = dir.file("ro");
    fs::create_directories(ro);
    Unmount unmount;
    std::string why;
    if (::geteuid() == 0) {  // root writes through permissions: a read-only file system instead
        if (!mount_tmpfs(ro, "ro,size=1m", why)) GTEST_SKIP() << why;
        unmount.dir = ro;
    } else {
        ASSERT_EQ(::chmod(ro.c_str(), 0555), 0);
    }
    const Child r = run({kBin, "render", kBall, "-o", ro + "/x.png"}, work);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find("ro/x.png: cannot write image: "), std::string::npos) << r.err;
    EXPECT_TRUE(r.err.find("Read-only file system") != std::string::npos ||
                r.err.find("Permission denied") != std::string::npos)
        << r.err;
    const Child b =
        run({kBin, "batch", frames_manifest(work, 24, 256, 192, "png"), "-o", ro}, work);
    EXPECT_EQ(b.status, 2) << b.err;
    EXPECT_NE(b.err.find("ro: cannot write into the output folder: "), std::string::npos) << b.err;
    EXPECT_EQ(std::count(b.err.begin(), b.err.end(), '\n'), 1) << "one line:\n" << b.err;
    EXPECT_TRUE(fs::is_empty(ro));
    if (::geteuid() != 0) ::chmod(ro.c_str(), 0755);
}

TEST(Hostile, AFullDiskStopsTheBatchAndARerunWithSkipExistingFinishesIt) {
    // A 2 MiB tmpfs takes a few 384x288 EXR frames (about 0.5 MB each) and then no more.
    TempDir dir, work;
    const std::string out = dir.file("disk");
    fs::create_directories(out);
    std::string why;
    if (!mount_tmpfs(out, "size=2m", why)) GTEST_SKIP() << why;
    Unmount unmount{out};
    const std::string m = frames_manifest(work, 12, 384, 288, "exr");
    const Child full = run({kBin, "batch", m, "-o", out, "--quiet"}, work);
    EXPECT_EQ(full.status, 2) << full.err;
    EXPECT_NE(full.err.find("cannot write image: No space left on device"), std::string::npos)
        << full.err;
    EXPECT_NE(full.err.find("the batch stopped: nothing can be written into"), std::string::npos)
        << full.err;
    EXPECT_NE(full.err.find("--skip-existing"), std::string::npos) << full.err;
    EXPECT_TRUE(temporaries(out).empty()) << "a partial file was left";
    std::vector<std::string> first;  // what the full disk took: whole frames only
    std::map<std::string, std::string> bytes;
    for (int f = 0; f < 12; ++f)
        if (testing::file_exists(out + "/" + frame_name(f, "exr"))) {
            first.push_back(frame_name(f, "exr"));
            bytes[first.back()] = testing::read_file(out + "/" + first.back());
        }
    ASSERT_GE(first.size(), 1u);
    ASSERT_LT(first.size(), 12u) << "the disk never filled";

    ASSERT_EQ(::mount("tmpfs", out.c_str(), "tmpfs", MS_REMOUNT, "size=64m"), 0)
        << std::strerror(errno);
    const Child again = run({kBin, "batch", m, "-o", out, "--quiet", "--skip-existing"}, work);
    ASSERT_EQ(again.status, 0) << again.err;
    for (int f = 0; f < 12; ++f)
        EXPECT_TRUE(testing::file_exists(out + "/" + frame_name(f, "exr"))) << f;
    for (const std::string& name : first)
        EXPECT_EQ(testing::read_file(out + "/" + name), bytes[name]) << name << " was rewritten";
    const nlohmann::json rep =
        nlohmann::json::parse(testing::read_file(out + "/batch-report.json"));
    EXPECT_EQ(rep["summary"]["skipped"].get<size_t>(), first.size());
    EXPECT_EQ(rep["summary"]["ok"].get<size_t>(), 12 - first.size());
    // The frame the disk refused is whole now.
    const std::string refused = frame_name(static_cast<int>(first.size()), "exr");
    EXPECT_TRUE(temporaries(out).empty());
    EXPECT_GT(fs::file_size(out + "/" + refused), 1000u);
}

TEST(Hostile, SigintMidBatchLeavesNoPartialFileAndARerunFinishes) {
    TempDir work, out;
    const std::string m = frames_manifest(work, 8, 640, 480, "exr");
    const std::string err = work.file("batch.err");
    const pid_t pid = spawn({kBin, "batch", m, "-o", out.path()}, err);
    bool started = false;  // the first frame is written: the batch is in the middle
    for (int i = 0; i < 1500 && !started; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        started = testing::file_exists(out.file(frame_name(0, "exr")));
    }
    ASSERT_TRUE(started) << "the batch never wrote a frame";
    ::kill(pid, SIGINT);
    const Child c = wait_child(pid, err);
    // Cleaned up, then died of the signal (a shell sees 130), so a calling script stops too.
    EXPECT_TRUE(c.signalled && c.signal == SIGINT) << "status " << c.status << "\n" << c.err;
    EXPECT_NE(c.err.find("clshade: batch interrupted by SIGINT after "), std::string::npos)
        << c.err;
    EXPECT_NE(c.err.find("run the same command with --skip-existing to finish"), std::string::npos)
        << c.err;
    EXPECT_TRUE(temporaries(out.path()).empty()) << "a partial file was left";
    const nlohmann::json rep =
        nlohmann::json::parse(testing::read_file(out.file("batch-report.json")));
    EXPECT_EQ(rep["summary"]["interrupted"], "SIGINT");
    const size_t done = rep["summary"]["ok"].get<size_t>();
    EXPECT_GE(done, 1u);
    EXPECT_EQ(rep["summary"]["not_done"].get<size_t>(), 8 - done);

    const auto again = testing::run_command(kBin + " batch '" + m + "' -o '" + out.path() +
                                            "' --skip-existing --quiet");
    ASSERT_EQ(again.status, 0) << again.err;
    for (int f = 0; f < 8; ++f)
        EXPECT_TRUE(testing::file_exists(out.file(frame_name(f, "exr")))) << f;
    const nlohmann::json rep2 =
        nlohmann::json::parse(testing::read_file(out.file("batch-report.json")));
    EXPECT_EQ(rep2["summary"]["skipped"].get<size_t>(), done);
    EXPECT_TRUE(rep2["summary"]["interrupted"].is_null());
}

TEST(Hostile, SigtermMidRenderLeavesNothing) {
    TempDir work, out;
    const std::string err = work.file("render.err");
    const pid_t pid = spawn({kBin, "render", kBall, "-o", out.file("big.exr"), "--aov", "--width",
                             "4096", "--height", "4096"},
                            err);
    bool writing = false;  // the temporary exists: shading has begun
    for (int i = 0; i < 1500 && !writing; ++i) {
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
        writing = !temporaries(out.path()).empty();
    }
    ASSERT_TRUE(writing) << "the render never started writing";
    ::kill(pid, SIGTERM);
    const Child c = wait_child(pid, err);
    EXPECT_TRUE(c.signalled && c.signal == SIGTERM) << "status " << c.status << "\n" << c.err;
    EXPECT_NE(c.err.find("clshade: interrupted by SIGTERM: "), std::string::npos) << c.err;
    EXPECT_NE(c.err.find("big.exr was not written (no partial file is left)"), std::string::npos)
        << c.err;
    EXPECT_TRUE(fs::is_empty(out.path())) << "a partial file was left";
}

}  // namespace
}  // namespace clshade
