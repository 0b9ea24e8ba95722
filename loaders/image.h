// clshade — a shaded frame as the kernels (and, converted, the reference) produce it and the image
// writers, the validator and the batch runner read it. No OpenCL here: whoever writes or compares
// images does not need the device headers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace clshade {

struct ShadedImage {
    int width = 0, height = 0;
    std::vector<float> rgb;              // width·height·3, linear; background where uncovered
    std::vector<unsigned char> covered;  // 1 where a triangle covers the pixel centre
    // AOVs (SPEC §4), filled only when asked: per pixel, 3 floats (P, N, Ka, Kd, Ks), 2 (uv:
    // the texture coordinates, SPEC §3.6) or 1 (Ns).
    std::vector<float> P, N, Ka, Kd, Ks, Ns, uv;
    std::vector<std::int32_t> primid;
    double shade_ms =
        0;  // the shading step: compaction, resolve + shade kernels, transfers, scatter

    bool has_aov() const { return !primid.empty(); }
    // An image of `rows` rows (all zeros, background-free), with AOV planes when `aov`.
    void allocate(int w, int rows, bool aov);
    // Copies `band` (rows y0 … y0 + band.height − 1 of this image, same width) into this image.
    void paste(int y0, const ShadedImage& band);
};

// Where a frame goes as it is shaded: the kernels shade in bands of rows, top to bottom, and hand
// each band to a sink (an image in memory, an image file written scanline by scanline), so that
// a frame's peak memory is one band plus what the sink keeps.
// Rows of a frame that a band can be written into where they will stay: 3 floats a pixel of
// rgb and one byte of covered, row after row from the band's first pixel.
struct BandSpan {
    float* rgb = nullptr;
    unsigned char* covered = nullptr;
};

class ImageSink {
public:
    virtual ~ImageSink() = default;
    // Rows y0 … y0 + band.height − 1; called in order, top to bottom, covering the frame once.
    virtual void write_band(int y0, const ShadedImage& band) = 0;
    // A sink that keeps the whole frame may hand out rows y0 … y0 + rows − 1 of its colour and
    // coverage, for a band without AOVs to be written in place: that band is then not passed to
    // write_band (no copy). The default, {}: every band is passed to write_band.
    virtual BandSpan band_in_place(int y0, int rows) {
        (void)y0, (void)rows;
        return {};
    }
};

// A sink that keeps the whole frame (validate, tests).
class ImageAccumulator : public ImageSink {
public:
    ImageAccumulator(int width, int height, bool aov) { image.allocate(width, height, aov); }
    void write_band(int y0, const ShadedImage& band) override { image.paste(y0, band); }
    // In place only while the frame has no AOV planes (they would be left unwritten).
    BandSpan band_in_place(int y0, int rows) override {
        if (image.has_aov() || y0 < 0 || rows < 0 || y0 + rows > image.height) return {};
        const std::size_t at = std::size_t(y0) * std::size_t(image.width);
        return {image.rgb.data() + at * 3, image.covered.data() + at};
    }
    ShadedImage image;
};

}  // namespace clshade
