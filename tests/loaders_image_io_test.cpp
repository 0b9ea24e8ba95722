// The image writers and reader (loaders/image_io.h) against SPEC §4: sRGB encoding (IEC 61966-2-1)
// at its breakpoint, exposure as exactly 2^E, 8-bit rounding, JPEG and EXR written and read back,
// and the atomic write: a write that fails leaves the old file as it was and no temporary behind.
// Expected values are the standard's formulas evaluated in double here, with the numbers they give
// written beside them.
#include <limits>

#include <gtest/gtest.h>

#include <sys/resource.h>

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "common/errors.h"
#include "loaders/image_io.h"
#include "tests/support/process.h"

namespace clshade {
namespace {

namespace fs = std::filesystem;
using testing::read_file;
using testing::TempDir;

// IEC 61966-2-1, the two pieces, in double.
double srgb_linear_piece(double x) { return 12.92 * x; }
double srgb_power_piece(double x) { return 1.055 * std::pow(x, 1.0 / 2.4) - 0.055; }
double srgb_reference(double x) {
    x = std::clamp(x, 0.0, 1.0);
    return x <= 0.0031308 ? srgb_linear_piece(x) : srgb_power_piece(x);
}
// Its inverse: the linear value whose encoding is `e` (e in [0, 1]).
double srgb_decode(double e) {
    return e <= 0.04045 ? e / 12.92 : std::pow((e + 0.055) / 1.055, 2.4);
}

// Error of a float encoder against the double formulas, for an encoded value e: powf within
// 1 ulp (2^-23·e relative), 1.055 rounded to float (5e-8 relative), the product and the
// difference rounded (2^-24 each), 0.055 rounded (3e-10): under 2e-8 + 2.5e-7·e.
double float_slack(double e) { return 2e-8 + 2.5e-7 * e; }
// Near the breakpoint (e ≈ 0.0404) the same sum is 7.9e-9 + 4.7e-9 + 3.7e-9 + 1.9e-9 + 3e-10
// < 2e-8 for the power piece, and 12.92f·x is within 3e-9 of 12.92·x.
constexpr double kPowerSlackAtBreakpoint = 2e-8;
constexpr double kLinearSlackAtBreakpoint = 3e-9;

ShadedImage image(int w, int h, const std::vector<float>& rgb) {
    ShadedImage img;
    img.width = w;
    img.height = h;
    img.rgb = rgb;
    img.covered.assign(static_cast<size_t>(w) * h, 1);
    return img;
}

ShadedImage row_of(const std::vector<float>& values) {  // one pixel per value, R = G = B
    std::vector<float> rgb;
    for (float v : values) rgb.insert(rgb.end(), {v, v, v});
    return image(static_cast<int>(values.size()), 1, rgb);
}

struct Bytes {
    int width = 0, height = 0, channels = 0;
    std::vector<unsigned char> px;
};

Bytes read_bytes(const std::string& path) {
    Bytes b;
    auto in = OIIO::ImageInput::open(path);
    if (!in) {
        ADD_FAILURE() << "cannot open " << path << ": " << OIIO::geterror();
        return b;
    }
    b.width = in->spec().width;
    b.height = in->spec().height;
    b.channels = in->spec().nchannels;
    b.px.resize(static_cast<size_t>(b.width) * b.height * b.channels);
    EXPECT_TRUE(in->read_image(0, 0, 0, b.channels, OIIO::TypeDesc::UINT8, b.px.data()));
    return b;
}

std::vector<std::string> temporaries_in(const std::string& dir) {
    std::vector<std::string> found;
    for (const auto& e : fs::directory_iterator(dir)) {
        const std::string name = e.path().filename().string();
        if (name.size() > 1 && name[0] == '.' && name.find(".clshade-tmp-") != std::string::npos)
            found.push_back(name);
    }
    return found;
}

// --- sRGB --------------------------------------------------------------------------------------

TEST(SrgbEncode, NanEncodesAsBlack) {
    EXPECT_EQ(srgb_encode(std::numeric_limits<float>::quiet_NaN()), 0.0f);
    EXPECT_EQ(srgb_encode(-std::numeric_limits<float>::infinity()), 0.0f);
    EXPECT_EQ(srgb_encode(std::numeric_limits<float>::infinity()), srgb_encode(1.0f));
}

TEST(ImageIoSrgb, EndpointsAndClamping) {
    EXPECT_EQ(srgb_encode(0.0f), 0.0f);
    EXPECT_NEAR(srgb_encode(1.0f), 1.0, 1.2e-7);  // 1.055·1 − 0.055 = 1
    EXPECT_EQ(srgb_encode(-0.5f), 0.0f);          // clamped to 0 before encoding
    EXPECT_EQ(srgb_encode(-INFINITY), 0.0f);
    EXPECT_EQ(srgb_encode(2.0f), srgb_encode(1.0f));  // clamped to 1
    EXPECT_EQ(srgb_encode(1e30f), srgb_encode(1.0f));
    EXPECT_EQ(srgb_encode(INFINITY), srgb_encode(1.0f));
    // A mid value: 1.055·0.5^(1/2.4) − 0.055 = 0.7353569830...
    EXPECT_NEAR(srgb_encode(0.5f), 0.7353569830524495, float_slack(0.74));
    EXPECT_NEAR(srgb_power_piece(0.5), 0.7353569830524495, 1e-15);
}

TEST(ImageIoSrgb, BreakpointTakesTheLinearPieceAndJustAboveThePowerPiece) {
    const float at = 0.0031308f;
    const float above = std::nextafter(at, 1.0f);
    // At the breakpoint (float(0.0031308) = 0.00313080009) the pieces differ by 2.85e-8:
    // 12.92·x = 0.0404499372, the power piece 0.0404499086. More than either slack below, so
    // the float encoder shows which piece it used on each side.
    ASSERT_NEAR(srgb_linear_piece(at), 0.0404499372, 1e-10);
    ASSERT_NEAR(srgb_power_piece(at), 0.0404499086, 1e-10);
    ASSERT_GT(srgb_linear_piece(above) - srgb_power_piece(above), kPowerSlackAtBreakpoint);
    const double got_at = srgb_encode(at), got_above = srgb_encode(above);
    EXPECT_NEAR(got_at, srgb_linear_piece(at), kLinearSlackAtBreakpoint);
    EXPECT_LT(std::abs(got_at - srgb_linear_piece(at)), std::abs(got_at - srgb_power_piece(at)));
    EXPECT_NEAR(got_above, srgb_power_piece(above), kPowerSlackAtBreakpoint);
    // Away from the breakpoint the pieces differ by ≥ 1e-3: no doubt which one is used where.
    EXPECT_NEAR(srgb_encode(0.002f), srgb_linear_piece(0.002f), float_slack(0.03));  // 0.02584
    EXPECT_GT(std::abs(srgb_linear_piece(0.002) - srgb_power_piece(0.002)), 1e-3);
    EXPECT_NEAR(srgb_encode(0.005f), srgb_power_piece(0.005f), float_slack(0.06));  // 0.0610
    EXPECT_GT(std::abs(srgb_linear_piece(0.005) - srgb_power_piece(0.005)), 1e-3);
    // (The standard's pieces do not meet: just above the breakpoint the encoding is 2.6e-8 lower
    // than at it. An encoder "fixed" to be monotonic there is not IEC 61966-2-1.)
    EXPECT_LT(got_above, got_at);
}

TEST(ImageIoSrgb, EncodesWithinFloatRoundingAcrossTheRange) {
    for (int i = 0; i <= 1000; ++i) {
        const float x = static_cast<float>(std::pow(10.0, -6.0 + 6.0 * i / 1000.0));
        EXPECT_NEAR(srgb_encode(x), srgb_reference(x), float_slack(srgb_reference(x))) << x;
    }
}

// --- 8-bit files: exposure and rounding ------------------------------------------------------

TEST(ImageIoPng, ExposureIsExactlyTwoToTheE) {
    TempDir dir;
    // Hand values: code = round(255·srgb(v·2^E)):
    //   0.25·2 = 0.5 -> 0.735357·255 = 187.52 -> 188      0.1·2 = 0.2 -> 123.55 -> 124
    //   0.02·2 = 0.04 -> 56.33 -> 56                      0.6·2 = 1.2 -> clamped -> 255
    const ShadedImage a = row_of({0.25f, 0.1f, 0.02f, 0.6f});
    write_image(dir.file("e1.png"), a, {1.0f, false});
    const Bytes b = read_bytes(dir.file("e1.png"));
    ASSERT_EQ(b.channels, 3);
    const unsigned char want[4] = {188, 124, 56, 255};
    for (int i = 0; i < 4; ++i)
        for (int c = 0; c < 3; ++c) EXPECT_EQ(b.px[i * 3 + c], want[i]) << "pixel " << i;

    // v at E = 1, 2, −1, −3 encodes byte for byte as v·2^E at E = 0, for values all over the range.
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.0f, 1.2f);
    std::vector<float> values;
    for (int i = 0; i < 512; ++i) values.push_back(u(rng) * u(rng));
    for (int E : {1, 2, -1, -3}) {
        std::vector<float> scaled;
        for (float v : values) scaled.push_back(std::ldexp(v, E));  // exact
        write_image(dir.file("exposed.png"), row_of(values), {static_cast<float>(E), false});
        write_image(dir.file("scaled.png"), row_of(scaled), {});
        EXPECT_EQ(read_bytes(dir.file("exposed.png")).px, read_bytes(dir.file("scaled.png")).px)
            << "E = " << E;
    }
    // A fractional exposure: 2^0.5 = √2, applied before encoding (not to the encoded value).
    write_image(dir.file("half.png"), row_of({0.25f}), {0.5f, false});
    // 0.25·√2 = 0.353553 -> srgb 0.629083 -> 160.42 -> 160
    EXPECT_EQ(read_bytes(dir.file("half.png")).px[0],
              static_cast<unsigned char>(std::lround(255 * srgb_reference(0.25 * std::sqrt(2.0)))));
    EXPECT_EQ(read_bytes(dir.file("half.png")).px[0], 160);
}

TEST(ImageIoPng, EightBitRoundingAtHalfCodes) {
    TempDir dir;
    // Linear values whose encoding lands at k + 0.5 − ε and k + 0.5 + ε codes (ε = 0.01, far above
    // the float encoder's error of < 1e-4 codes): they must give k and k + 1. k ≤ 9 lies on the
    // linear piece (x = c / (255·12.92)), k ≥ 10 on the power piece.
    std::vector<float> values;
    std::vector<int> want;
    for (int k : {0, 1, 5, 9, 10, 50, 127, 200, 254}) {
        for (double eps : {-0.01, 0.01}) {
            const double code = k + 0.5 + eps;
            const double x = srgb_decode(code / 255.0);
            ASSERT_NEAR(255 * srgb_reference(x), code, 1e-9);
            values.push_back(static_cast<float>(x));
            want.push_back(eps < 0 ? k : k + 1);
        }
    }
    write_image(dir.file("r.png"), row_of(values), {});
    const Bytes b = read_bytes(dir.file("r.png"));
    ASSERT_EQ(b.width, static_cast<int>(values.size()));
    for (size_t i = 0; i < values.size(); ++i)
        for (int c = 0; c < 3; ++c)
            EXPECT_EQ(int(b.px[i * 3 + c]), want[i]) << "linear " << values[i] << ", channel " << c;
    // read_rgb decodes the 8-bit codes back to linear (IEC inverse).
    const RgbImage back = read_rgb(dir.file("r.png"));
    ASSERT_EQ(back.rgb.size(), values.size() * 3);
    for (size_t i = 0; i < values.size(); ++i)
        EXPECT_NEAR(back.rgb[i * 3], srgb_decode(want[i] / 255.0),
                    1e-6 * (1 + srgb_decode(want[i] / 255.0)));
}

TEST(ImageIoJpeg, WrittenAndReadBackWithinJpegTolerance) {
    TempDir dir;
    const int W = 32, H = 24;
    // A gradient smooth in code space (at most 2 codes from pixel to pixel in every channel),
    // made of the linear values that encode exactly to those codes.
    std::vector<float> rgb;
    std::vector<int> codes;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x)
            for (int code : {40 + 2 * x, 60 + 2 * y, 100 + x + y}) {
                codes.push_back(code);
                rgb.push_back(static_cast<float>(srgb_decode(code / 255.0)));
            }
    const std::string path = dir.file("g.jpg");
    write_image(path, image(W, H, rgb), {});
    const std::string bytes = read_file(path);
    ASSERT_GE(bytes.size(), 3u);
    EXPECT_EQ(static_cast<unsigned char>(bytes[0]), 0xFF);  // JPEG SOI marker FF D8 FF
    EXPECT_EQ(static_cast<unsigned char>(bytes[1]), 0xD8);
    EXPECT_EQ(static_cast<unsigned char>(bytes[2]), 0xFF);
    const Bytes b = read_bytes(path);
    ASSERT_EQ(b.width, W);
    ASSERT_EQ(b.height, H);
    ASSERT_EQ(b.channels, 3);
    // JPEG's losses on this image: chroma subsampled 2×2 (4:2:0) averages neighbours at most
    // 2 codes apart, and quality 95 quantises the DCT by about a code: each code within 4 of
    // the exact encoding, the mean within 1. (A wrong quality, colour space or channel order
    // is off by tens of codes.)
    int worst = 0;
    double sum = 0;
    for (size_t i = 0; i < rgb.size(); ++i) {
        const int exact = static_cast<int>(std::lround(255 * srgb_reference(rgb[i])));
        ASSERT_EQ(exact, codes[i]);
        const int d = std::abs(int(b.px[i]) - exact);
        worst = std::max(worst, d);
        sum += d;
    }
    EXPECT_LE(worst, 4);
    EXPECT_LE(sum / rgb.size(), 1.0);
    // read_rgb: the same codes, sRGB-decoded.
    const RgbImage back = read_rgb(path);
    ASSERT_EQ(back.rgb.size(), rgb.size());
    for (size_t i = 0; i < rgb.size(); ++i)
        EXPECT_NEAR(back.rgb[i], srgb_decode(b.px[i] / 255.0), 1e-6) << i;
}

// --- EXR: every channel, bit for bit ----------------------------------------------------------

uint32_t bits(float f) {
    uint32_t u;
    std::memcpy(&u, &f, sizeof u);
    return u;
}

TEST(ImageIoExr, EveryChannelReadsBackBitExact) {
    TempDir dir;
    const int W = 3, H = 2;
    const size_t n = W * H;
    // Values no half-float or 8-bit path would keep: thirds, tenths, a subnormal, −0, the
    // largest float, primids up to 2^24 − 1 (the largest integer a float holds exactly).
    const float awkward[] = {1.0f / 3,    0.1f,  -2.5e-3f, 1e-40f,   -0.0f,           3.4028235e38f,
                             123456.789f, -7.0f, 0.7f,     65504.5f, 1.0f + 0x1p-23f, 42.0f};
    size_t next = 0;
    auto fill = [&](std::vector<float>& v, size_t count) {
        v.resize(count);
        for (float& f : v) {  // the list over and over, negated every other round
            const size_t k = next++;
            f = (k / std::size(awkward)) % 2 ? -awkward[k % std::size(awkward)]
                                             : awkward[k % std::size(awkward)];
        }
    };
    ShadedImage img;
    img.width = W;
    img.height = H;
    fill(img.rgb, n * 3);
    img.covered = {1, 0, 1, 1, 0, 0};
    fill(img.P, n * 3);
    fill(img.N, n * 3);
    fill(img.Ka, n * 3);
    fill(img.Kd, n * 3);
    fill(img.Ks, n * 3);
    fill(img.Ns, n);
    fill(img.uv, n * 2);
    img.primid = {0, -1, 7, 16777215, -1, 12345};

    const std::vector<std::string> names = {"R",    "G",    "B",      "A",    "P.X",  "P.Y",
                                            "P.Z",  "N.X",  "N.Y",    "N.Z",  "Ka.R", "Ka.G",
                                            "Ka.B", "Kd.R", "Kd.G",   "Kd.B", "Ks.R", "Ks.G",
                                            "Ks.B", "Ns",   "primid", "uv.U", "uv.V"};
    auto expected = [&](size_t p, const std::string& ch) -> float {
        auto c3 = [&](const std::vector<float>& v, char axis) {
            const int c = axis == 'X' || axis == 'R' ? 0 : axis == 'Y' || axis == 'G' ? 1 : 2;
            return v[p * 3 + c];
        };
        if (ch.size() == 1 && ch != "A")
            return img.rgb[p * 3 + (ch == "R" ? 0 : ch == "G" ? 1 : 2)];
        if (ch == "A") return img.covered[p] ? 1.0f : 0.0f;
        if (ch == "Ns") return img.Ns[p];
        if (ch == "primid") return static_cast<float>(img.primid[p]);
        if (ch == "uv.U" || ch == "uv.V") return img.uv[p * 2 + (ch == "uv.U" ? 0 : 1)];
        const std::string group = ch.substr(0, ch.find('.'));
        const char axis = ch.back();
        if (group == "P") return c3(img.P, axis);
        if (group == "N") return c3(img.N, axis);
        if (group == "Ka") return c3(img.Ka, axis);
        if (group == "Kd") return c3(img.Kd, axis);
        return c3(img.Ks, axis);
    };

    for (bool aov : {false, true}) {
        const std::string path = dir.file(aov ? "aov.exr" : "beauty.exr");
        write_image(path, img, {0.0f, aov});
        auto in = OIIO::ImageInput::open(path);
        ASSERT_TRUE(in) << OIIO::geterror();
        const OIIO::ImageSpec& spec = in->spec();
        std::vector<std::string> want(names.begin(), names.begin() + (aov ? names.size() : 4));
        ASSERT_EQ(spec.nchannels, static_cast<int>(want.size()));
        const std::vector<std::string> got_names(spec.channelnames.begin(),
                                                 spec.channelnames.end());
        // Exactly these channels (OpenEXR stores them sorted by name, so reading reorders them;
        // each is looked up by its name).
        std::vector<std::string> sorted_got = got_names;
        std::sort(sorted_got.begin(), sorted_got.end());
        std::sort(want.begin(), want.end());
        EXPECT_EQ(sorted_got, want);
        EXPECT_EQ(spec.alpha_channel,
                  int(std::find(got_names.begin(), got_names.end(), "A") - got_names.begin()));
        EXPECT_EQ(spec.format, OIIO::TypeDesc::FLOAT);
        std::vector<float> px(n * spec.nchannels);
        ASSERT_TRUE(in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT, px.data()));
        for (size_t p = 0; p < n; ++p)
            for (int c = 0; c < spec.nchannels; ++c) {
                const float e = expected(p, got_names[c]);
                EXPECT_EQ(bits(px[p * spec.nchannels + c]), bits(e))
                    << got_names[c] << " of pixel " << p << ": " << px[p * spec.nchannels + c]
                    << " vs " << e;
            }
        // read_rgb gives the beauty back unchanged (float files are not decoded).
        const RgbImage back = read_rgb(path);
        ASSERT_EQ(back.rgb.size(), n * 3);
        for (size_t i = 0; i < n * 3; ++i) EXPECT_EQ(bits(back.rgb[i]), bits(img.rgb[i])) << i;
    }
    EXPECT_TRUE(temporaries_in(dir.path()).empty());
}

// --- atomic writes ----------------------------------------------------------------------------

// Limits the size of any file this process writes (RLIMIT_FSIZE), with SIGXFSZ ignored so that a
// write past it fails with EFBIG: a disk filling up mid-write, which works as root too.
class FileSizeLimit {
public:
    explicit FileSizeLimit(rlim_t bytes) {
        getrlimit(RLIMIT_FSIZE, &old_);
        old_handler_ = std::signal(SIGXFSZ, SIG_IGN);
        rlimit r = old_;
        r.rlim_cur = bytes;
        ok_ = setrlimit(RLIMIT_FSIZE, &r) == 0;
    }
    ~FileSizeLimit() {
        setrlimit(RLIMIT_FSIZE, &old_);
        std::signal(SIGXFSZ, old_handler_);
    }
    bool ok() const { return ok_; }

private:
    rlimit old_{};
    void (*old_handler_)(int) = nullptr;
    bool ok_ = false;
};

ShadedImage noise(int w, int h) {  // incompressible: every format's file is large
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(0.0f, 1.0f);
    std::vector<float> rgb(static_cast<size_t>(w) * h * 3);
    for (float& v : rgb) v = u(rng);
    return image(w, h, rgb);
}

// The child side of write_with_size_limit: run only when it names a path.
TEST(ImageIoAtomicChild, DISABLED_WriteUnderSizeLimit) {
    const char* path = std::getenv("CLSHADE_TEST_LIMITED_WRITE");
    if (!path) GTEST_SKIP() << "run by write_with_size_limit in a process of its own";
    const ShadedImage img = noise(256, 256);
    std::string result = "threw something other than InputError";
    {
        FileSizeLimit limit(4096);  // the new file is ≥ 40 kB in every format
        ASSERT_TRUE(limit.ok());
        try {
            write_image(path, img, {});
            result = "returned";
        } catch (const InputError& e) {
            result = e.file() == path ? "threw" : "threw an InputError naming " + e.file();
        } catch (...) {}
    }
    std::printf("RESULT %s\n", result.c_str());
    std::fflush(stdout);
}

// Writes a 256×256 noise image over `path` in a fresh process (this test binary, running the
// test above) whose files may not grow past 4 kB, and says how that went: "threw" (an
// InputError naming the file), "returned" (no error), or how the process ended. A process of its
// own, because an image library may end the process on a write error.
std::string write_with_size_limit(const std::string& path) {
    const std::string self = fs::read_symlink("/proc/self/exe").string();
    const auto r =
        testing::run_command("CLSHADE_TEST_LIMITED_WRITE='" + path + "' '" + self +
                             "' --gtest_filter=ImageIoAtomicChild.DISABLED_WriteUnderSizeLimit"
                             " --gtest_also_run_disabled_tests");
    const size_t at = r.out.find("RESULT ");
    if (at == std::string::npos)
        return "the process ended (status " + std::to_string(r.status) +
               ") before the write returned: " + r.err.substr(0, 200);
    return r.out.substr(at + 7, r.out.find('\n', at) - at - 7);
}

// A failed write of `name`: the old file is left byte for byte, no temporary is left, and the
// writer says so; without the limit the same write succeeds and replaces the file.
void expect_failed_write_leaves_old_file(const TempDir& dir, const std::string& name) {
    const std::string path = dir.file(name);
    write_image(path, row_of({0.1f, 0.5f, 0.9f}), {});  // the file that must survive
    const std::string before = read_file(path);
    ASSERT_FALSE(before.empty());
    EXPECT_EQ(write_with_size_limit(path), "threw") << name;
    const std::string after = read_file(path);
    EXPECT_TRUE(after == before) << name << " changed: " << after.size() << " bytes, was "
                                 << before.size();
    EXPECT_EQ(temporaries_in(dir.path()), std::vector<std::string>{}) << name;
    write_image(path, noise(256, 256), {});
    EXPECT_TRUE(read_file(path) != before) << name;
    EXPECT_GT(read_file(path).size(), 40000u) << name;
    EXPECT_TRUE(temporaries_in(dir.path()).empty()) << name;
}

TEST(ImageIoAtomic, AnExrWriteThatFailsMidwayLeavesTheOldFileAndNoTemporary) {
    TempDir dir;
    expect_failed_write_leaves_old_file(dir, "out.exr");
}

// OpenImageIO 2.4's PNG writer reports success after a short write and libjpeg's error_exit ends
// the process on one: loaders/image_io.cpp encodes PNG/JPEG in memory and writes the bytes itself.
TEST(ImageIoAtomic, An8BitWriteThatFailsMidwayLeavesTheOldFileAndNoTemporary) {
    TempDir dir;
    expect_failed_write_leaves_old_file(dir, "out.png");
    expect_failed_write_leaves_old_file(dir, "out.jpg");
}

TEST(ImageIoAtomic, AFailedRenameLeavesTheTargetAndNoTemporary) {
    TempDir dir;
    for (const char* name : {"busy.exr", "busy.png"}) {
        // The target is a non-empty folder: the image is written whole under the temporary name,
        // and the rename over the target fails (EISDIR / ENOTEMPTY), root or not.
        const std::string path = dir.file(name);
        const std::string inner = dir.write(std::string(name) + "/keep.txt", "precious\n");
        bool threw = false;
        try {
            write_image(path, row_of({0.5f}), {});
        } catch (const InputError& e) {
            threw = true;
            EXPECT_EQ(e.file(), path);
            EXPECT_NE(std::string(e.what()).find("cannot write image"), std::string::npos)
                << e.what();
        }
        EXPECT_TRUE(threw) << name;
        EXPECT_TRUE(fs::is_directory(path));
        EXPECT_EQ(read_file(inner), "precious\n");
        EXPECT_EQ(std::distance(fs::directory_iterator(path), fs::directory_iterator()), 1);
        EXPECT_EQ(temporaries_in(dir.path()), std::vector<std::string>{}) << name;
    }
}

TEST(ImageIoAtomic, BadPathsAreRefusedBeforeAnyWork) {
    TempDir dir;
    EXPECT_THROW(write_image(dir.file("x.bmp"), row_of({0.5f}), {}), InputError);
    EXPECT_THROW(write_image(dir.file("x.png"), row_of({0.5f}), {0.0f, true}),
                 InputError);  // AOVs need EXR
    EXPECT_THROW(write_image(dir.file("missing/x.exr"), row_of({0.5f}), {}), InputError);
    EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 0);
}

}  // namespace
}  // namespace clshade
