#include "loaders/image_io.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <OpenImageIO/imageio.h>

#include "common/errors.h"
#include "common/files.h"

namespace clshade {

namespace fs = std::filesystem;
using OIIO::ImageInput;
using OIIO::ImageOutput;
using OIIO::ImageSpec;
using OIIO::TypeDesc;

namespace {

bool is_exr(const std::string& path) { return lower_extension(path) == ".exr"; }

void write_image_atomically(const std::string& path, const ImageSpec& spec, TypeDesc data_type,
                            const void* data) {
    write_atomically(
        path,
        [&](const std::string& tmp) {
            auto fail = [&](const std::string& why) {
                throw InputError(path, "", "cannot write image: " + why);
            };
            std::unique_ptr<ImageOutput> out = ImageOutput::create(tmp);
            if (!out) fail(OIIO::geterror());
            if (!out->open(tmp, spec)) fail(out->geterror());
            if (!out->write_image(data_type, data)) fail(out->geterror());
            if (!out->close()) fail(out->geterror());
        },
        "cannot write image");
}

}  // namespace

float srgb_encode(float x) {
    x = std::clamp(x, 0.0f, 1.0f);
    return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}

void check_output_path(const std::string& path, bool aov) {
    std::string ext = lower_extension(path);
    if (ext != ".exr" && ext != ".png" && ext != ".jpg" && ext != ".jpeg")
        throw InputError(path, "", "unsupported output format '" + ext +
                                       "' (use .exr, .png, .jpg or .jpeg)");
    if (aov && ext != ".exr")
        throw InputError(path, "", "--aov needs an .exr output (AOVs are float channels)");
    fs::path dir = fs::path(path).parent_path();
    if (!dir.empty() && !fs::is_directory(dir))
        throw InputError(path, "", "output folder '" + dir.string() + "' does not exist");
}

void write_image(const std::string& path, const ShadedImage& img, const WriteOptions& options) {
    check_output_path(path, options.aov);
    const size_t pixels = static_cast<size_t>(img.width) * img.height;
    if (is_exr(path)) {
        std::vector<std::string> names = {"R", "G", "B", "A"};
        if (options.aov)
            for (const char* n : {"P.X", "P.Y", "P.Z", "N.X", "N.Y", "N.Z", "Ka.R", "Ka.G", "Ka.B",
                                  "Kd.R", "Kd.G", "Kd.B", "Ks.R", "Ks.G", "Ks.B", "Ns", "primid"})
                names.push_back(n);
        const size_t nch = names.size();
        std::vector<float> data(pixels * nch);
        for (size_t p = 0; p < pixels; ++p) {
            float* d = &data[p * nch];
            for (int c = 0; c < 3; ++c) d[c] = img.rgb[p * 3 + c];
            d[3] = img.covered[p] ? 1.0f : 0.0f;
            if (options.aov) {
                for (int c = 0; c < 3; ++c) {
                    d[4 + c] = img.P[p * 3 + c];
                    d[7 + c] = img.N[p * 3 + c];
                    d[10 + c] = img.Ka[p * 3 + c];
                    d[13 + c] = img.Kd[p * 3 + c];
                    d[16 + c] = img.Ks[p * 3 + c];
                }
                d[19] = img.Ns[p];
                d[20] = static_cast<float>(img.primid[p]);  // exact for indices below 2^24
            }
        }
        ImageSpec spec(img.width, img.height, static_cast<int>(nch), TypeDesc::FLOAT);
        spec.channelnames = names;
        spec.alpha_channel = 3;
        spec.attribute("compression", "zip");
        // OpenImageIO stamps EXRs with the current time (capDate) unless DateTime is set; an
        // empty one keeps renders of the same input bit-identical.
        spec.attribute("DateTime", "");
        write_image_atomically(path, spec, TypeDesc::FLOAT, data.data());
        return;
    }
    const float scale = std::exp2(options.exposure);
    std::vector<unsigned char> data(pixels * 3);
    for (size_t i = 0; i < pixels * 3; ++i)
        data[i] = static_cast<unsigned char>(std::lround(srgb_encode(img.rgb[i] * scale) * 255.0f));
    ImageSpec spec(img.width, img.height, 3, TypeDesc::UINT8);
    spec.attribute("oiio:ColorSpace", "sRGB");
    if (lower_extension(path) != ".png") spec.attribute("CompressionQuality", 95);
    write_image_atomically(path, spec, TypeDesc::UINT8, data.data());
}

void write_rgb(const std::string& path, int width, int height, const std::vector<float>& rgb) {
    ShadedImage img;
    img.width = width;
    img.height = height;
    img.rgb = rgb;
    img.covered.assign(static_cast<size_t>(width) * height, 1);
    write_image(path, img, {});
}

RgbImage read_rgb(const std::string& path) {
    std::error_code ec;
    if (!fs::exists(path, ec)) throw InputError(path, "", "image file not found");
    std::unique_ptr<ImageInput> in = ImageInput::open(path);
    if (!in) throw InputError(path, "", "cannot read image: " + OIIO::geterror());
    const ImageSpec& spec = in->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
        throw InputError(path, "", "image has no pixels");
    if (static_cast<double>(spec.width) * spec.height > 256.0 * 1024 * 1024)
        throw InputError(path, "", "image is too large (" + std::to_string(spec.width) + "x" +
                                       std::to_string(spec.height) + ")");
    const int nch = spec.nchannels;
    std::vector<float> data(static_cast<size_t>(spec.width) * spec.height * nch);
    if (!in->read_image(0, 0, 0, nch, TypeDesc::FLOAT, data.data()))
        throw InputError(path, "", "cannot decode image: " + in->geterror());
    const bool eight_bit = spec.format.basetype == TypeDesc::UINT8 ||
                           spec.format.basetype == TypeDesc::UINT16;
    RgbImage out;
    out.width = spec.width;
    out.height = spec.height;
    out.rgb.resize(static_cast<size_t>(spec.width) * spec.height * 3);
    auto decode = [](float v) {  // sRGB -> linear
        return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
    };
    for (size_t p = 0; p < static_cast<size_t>(spec.width) * spec.height; ++p)
        for (int c = 0; c < 3; ++c) {
            float v = data[p * nch + std::min(c, nch - 1)];  // grey images: replicate
            out.rgb[p * 3 + c] = eight_bit ? decode(v) : v;
        }
    return out;
}

}  // namespace clshade
