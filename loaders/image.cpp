#include "loaders/image.h"

#include <algorithm>
#include <stdexcept>

namespace clshade {

void ShadedImage::allocate(int w, int rows, bool aov) {
    width = w;
    height = rows;
    const size_t n = static_cast<size_t>(w) * rows;
    rgb.assign(n * 3, 0.0f);
    covered.assign(n, 0);
    if (aov) {
        for (auto* v : {&P, &N, &Ka, &Kd, &Ks}) v->assign(n * 3, 0.0f);
        Ns.assign(n, 0.0f);
        uv.assign(n * 2, 0.0f);
        primid.assign(n, -1);
    } else {
        for (auto* v : {&P, &N, &Ka, &Kd, &Ks, &Ns, &uv}) v->clear();
        primid.clear();
    }
}

void ShadedImage::paste(int y0, const ShadedImage& band) {
    if (band.width != width || y0 < 0 || y0 + band.height > height)
        throw std::logic_error("ShadedImage::paste: band outside the image");
    const size_t at = static_cast<size_t>(y0) * width;
    const size_t n = static_cast<size_t>(band.width) * band.height;
    auto copy = [&](const auto& from, auto& to, size_t per) {
        if (to.empty() || from.empty()) return;
        std::copy(from.begin(), from.begin() + n * per, to.begin() + at * per);
    };
    copy(band.rgb, rgb, 3);
    copy(band.covered, covered, 1);
    copy(band.P, P, 3);
    copy(band.N, N, 3);
    copy(band.Ka, Ka, 3);
    copy(band.Kd, Kd, 3);
    copy(band.Ks, Ks, 3);
    copy(band.Ns, Ns, 1);
    copy(band.uv, uv, 2);
    copy(band.primid, primid, 1);
}

}  // namespace clshade
