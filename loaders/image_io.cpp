#include "loaders/image_io.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <OpenImageIO/filesystem.h>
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

}  // namespace

float srgb_encode(float x) {
    if (!(x > 0.0f)) return 0.0f;  // NaN too: a NaN pixel writes as black, not as undefined bits
    x = std::min(x, 1.0f);
    return x <= 0.0031308f ? 12.92f * x : 1.055f * std::pow(x, 1.0f / 2.4f) - 0.055f;
}

void check_output_path(const std::string& path, bool aov) {
    std::string ext = lower_extension(path);
    if (ext != ".exr" && ext != ".png" && ext != ".jpg" && ext != ".jpeg")
        throw InputError(path, "",
                         "unsupported output format '" + ext + "' (use .exr, .png, .jpg or .jpeg)");
    if (aov && ext != ".exr")
        throw InputError(path, "", "--aov needs an .exr output (AOVs are float channels)");
    fs::path dir = fs::path(path).parent_path();
    if (!dir.empty() && !fs::is_directory(dir))
        throw InputError(path, "", "output folder '" + dir.string() + "' does not exist");
}

namespace {

const char* const kAovChannels[] = {"P.X",  "P.Y",  "P.Z",    "N.X",  "N.Y",  "N.Z",  "Ka.R",
                                    "Ka.G", "Ka.B", "Kd.R",   "Kd.G", "Kd.B", "Ks.R", "Ks.G",
                                    "Ks.B", "Ns",   "primid", "uv.U", "uv.V"};

}  // namespace

// EXR goes to its temporary file scanline by scanline (OpenEXR reports every I/O error, and the
// frame can be gigabytes). PNG and JPEG are encoded into memory through an IOProxy and their bytes
// written with write_file_atomically: OpenImageIO 2.4's PNG writer reports success after a short
// write, and libjpeg's error_exit ends the process on one, so the file layer must be ours. Their
// encoded size is a fraction of the frame (8 bits a channel, compressed).
struct ImageFileWriter::Impl {
    std::string path, tmp;
    std::vector<unsigned char> encoded;  // PNG/JPEG bytes
    std::unique_ptr<OIIO::Filesystem::IOVecOutput> memory;
    int width = 0, height = 0;
    WriteOptions options;
    bool exr = false;
    int channels = 0;
    int next_row = 0;
    std::unique_ptr<ImageOutput> out;
    bool committed = false;

    [[noreturn]] void fail(const std::string& why) {
        if (out) out->close();
        out.reset();
        // OpenEXR says only "File output failed": name the reason when it is the folder's (a
        // full disk, a read-only file system, no permission). Asked while the partial temporary
        // still holds its space, so that a disk this image filled reads as full.
        const std::string problem = folder_write_problem(fs::path(path).parent_path().string());
        std::error_code ec;
        fs::remove(tmp, ec);
        if (problem.empty()) throw InputError(path, "", "cannot write image: " + why);
        throw UnwritableFolderError(
            path, "",
            "cannot write image: " + problem + (why.empty() ? std::string() : " (" + why + ")"));
    }
};

ImageFileWriter::ImageFileWriter(const std::string& path, int width, int height,
                                 const WriteOptions& options)
    : impl_(std::make_unique<Impl>()) {
    check_output_path(path, options.aov);
    Impl& m = *impl_;
    m.path = path;
    m.tmp = temp_path_beside(path);
    m.width = width;
    m.height = height;
    m.options = options;
    m.exr = is_exr(path);
    ImageSpec spec;
    if (m.exr) {
        std::vector<std::string> names = {"R", "G", "B", "A"};
        if (options.aov)
            names.insert(names.end(), std::begin(kAovChannels), std::end(kAovChannels));
        m.channels = static_cast<int>(names.size());
        spec = ImageSpec(width, height, m.channels, TypeDesc::FLOAT);
        spec.channelnames = names;
        spec.alpha_channel = 3;
        spec.attribute("compression", "zip");
        // OpenImageIO stamps EXRs with the current time (capDate) unless DateTime is set; an
        // empty one keeps renders of the same input bit-identical.
        spec.attribute("DateTime", "");
    } else {
        m.channels = 3;
        spec = ImageSpec(width, height, 3, TypeDesc::UINT8);
        spec.attribute("oiio:ColorSpace", "sRGB");
        if (lower_extension(path) != ".png") spec.attribute("CompressionQuality", 95);
    }
    if (m.exr) {
        m.out = ImageOutput::create(m.tmp);
        if (!m.out) m.fail(OIIO::geterror());
        if (!m.out->open(m.tmp, spec)) m.fail(m.out->geterror());
    } else {
        m.memory = std::make_unique<OIIO::Filesystem::IOVecOutput>(m.encoded);
        m.out = ImageOutput::create(path, m.memory.get());
        if (!m.out) m.fail(OIIO::geterror());
        if (!m.out->supports("ioproxy")) m.fail("this format cannot be encoded in memory");
        if (!m.out->open(path, spec)) m.fail(m.out->geterror());
    }
}

ImageFileWriter::~ImageFileWriter() {
    if (!impl_ || impl_->committed) return;
    if (impl_->out) impl_->out->close();
    std::error_code ec;
    fs::remove(impl_->tmp, ec);
}

void ImageFileWriter::write_band(int y0, const ShadedImage& band) {
    Impl& m = *impl_;
    if (!m.out) throw InputError(m.path, "", "cannot write image: the writer has failed before");
    if (y0 != m.next_row || band.width != m.width || y0 + band.height > m.height)
        throw std::logic_error("ImageFileWriter: bands must arrive in order and fit the image");
    if (m.options.aov && !band.has_aov())
        throw std::logic_error("ImageFileWriter: an --aov image needs bands with AOVs");
    const size_t pixels = static_cast<size_t>(band.width) * band.height;
    const size_t nch = static_cast<size_t>(m.channels);
    bool ok;
    if (m.exr) {
        std::vector<float> data(pixels * nch);
        for (size_t p = 0; p < pixels; ++p) {
            float* d = &data[p * nch];
            for (int c = 0; c < 3; ++c) d[c] = band.rgb[p * 3 + c];
            d[3] = band.covered[p] ? 1.0f : 0.0f;
            if (m.options.aov) {
                for (int c = 0; c < 3; ++c) {
                    d[4 + c] = band.P[p * 3 + c];
                    d[7 + c] = band.N[p * 3 + c];
                    d[10 + c] = band.Ka[p * 3 + c];
                    d[13 + c] = band.Kd[p * 3 + c];
                    d[16 + c] = band.Ks[p * 3 + c];
                }
                d[19] = band.Ns[p];
                d[20] = static_cast<float>(band.primid[p]);  // exact for indices below 2^24
                // uv (SPEC §3.6): 0 where a band was made without it (images built by hand)
                d[21] = band.uv.empty() ? 0.0f : band.uv[p * 2 + 0];
                d[22] = band.uv.empty() ? 0.0f : band.uv[p * 2 + 1];
            }
        }
        ok = m.out->write_scanlines(y0, y0 + band.height, 0, TypeDesc::FLOAT, data.data());
    } else {
        const float scale = std::exp2(m.options.exposure);
        std::vector<unsigned char> data(pixels * 3);
        for (size_t i = 0; i < pixels * 3; ++i)
            data[i] =
                static_cast<unsigned char>(std::lround(srgb_encode(band.rgb[i] * scale) * 255.0f));
        ok = m.out->write_scanlines(y0, y0 + band.height, 0, TypeDesc::UINT8, data.data());
    }
    if (!ok || m.out->has_error()) m.fail(m.out->geterror());
    m.next_row = y0 + band.height;
}

void ImageFileWriter::commit() {
    Impl& m = *impl_;
    if (!m.out) throw InputError(m.path, "", "cannot write image: the writer has failed before");
    if (m.next_row != m.height)
        throw std::logic_error("ImageFileWriter: commit before every row was written");
    if (!m.out->close() || m.out->has_error()) m.fail(m.out->geterror());
    m.out.reset();
    if (!m.exr) {
        m.memory.reset();
        write_file_atomically(m.path, std::string(m.encoded.begin(), m.encoded.end()),
                              "cannot write image");
        m.committed = true;
        return;
    }
    std::error_code ec;
    fs::rename(m.tmp, m.path, ec);  // atomic on POSIX: readers see the old file or the new one
    if (ec) {
        const std::string why = ec.message();
        fs::remove(m.tmp, ec);
        throw InputError(m.path, "", "cannot write image: " + why);
    }
    m.committed = true;
}

void write_image(const std::string& path, const ShadedImage& img, const WriteOptions& options) {
    ImageFileWriter w(path, img.width, img.height, options);
    w.write_band(0, img);
    w.commit();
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
        throw InputError(path, "",
                         "image is too large (" + std::to_string(spec.width) + "x" +
                             std::to_string(spec.height) + ")");
    const int nch = spec.nchannels;
    std::vector<float> data(static_cast<size_t>(spec.width) * spec.height * nch);
    if (!in->read_image(0, 0, 0, nch, TypeDesc::FLOAT, data.data()))
        throw InputError(path, "", "cannot decode image: " + in->geterror());
    const bool eight_bit =
        spec.format.basetype == TypeDesc::UINT8 || spec.format.basetype == TypeDesc::UINT16;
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
