// clshade — every image read or written goes through OpenImageIO (SPEC §4).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "loaders/image.h"

namespace clshade {

// Linear -> sRGB-encoded value in [0, 1] (IEC 61966-2-1), input clamped to [0, 1].
float srgb_encode(float linear);

struct WriteOptions {
    float exposure = 0.0f;  // PNG/JPEG: beauty × 2^exposure before encoding
    bool aov = false;       // EXR only: add the SPEC §4 AOV channels
};

// Throws InputError naming `path` when the extension is not .exr/.png/.jpg/.jpeg or when
// `--aov` is asked for a non-EXR file; checked before any work is done.
void check_output_path(const std::string& path, bool aov);

// An image file written band by band as the frame is shaded (SPEC §4): the scanlines go to a
// temporary file beside `path` (common/files.h) as they arrive, and commit() renames it into
// place, so the file appears whole or not at all and no whole-frame buffer is ever held. A
// writer destroyed without commit() (an error, an exception) removes its temporary.
class ImageFileWriter : public ImageSink {
public:
    ImageFileWriter(const std::string& path, int width, int height, const WriteOptions& options);
    ~ImageFileWriter() override;
    ImageFileWriter(const ImageFileWriter&) = delete;
    ImageFileWriter& operator=(const ImageFileWriter&) = delete;

    void write_band(int y0, const ShadedImage& band) override;  // bands in order, top to bottom
    void commit();  // every row written: close and rename over `path`. Throws InputError.

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

// Writes a whole image atomically (an ImageFileWriter with one band). On failure nothing is left
// behind and an InputError names the file.
void write_image(const std::string& path, const ShadedImage& img, const WriteOptions& options);

// Writes an 8-bit sRGB or float RGB image from a linear RGB buffer (w·h·3), atomically.
void write_rgb(const std::string& path, int width, int height, const std::vector<float>& rgb);

// Reads any image OpenImageIO knows as linear float RGB (8-bit images are sRGB-decoded).
struct RgbImage {
    int width = 0, height = 0;
    std::vector<float> rgb;
};
RgbImage read_rgb(const std::string& path);

}  // namespace clshade
