#pragma once
// The shared real captures (../shared/data/captures) for the fitting suites: PNG photos decoded
// with libpng's simplified API, and the 12 lights found on the chrome sphere.
#ifdef PTMKIT_TEST_HAVE_PNG
#include <png.h>

#include <string>
#include <vector>

#include "ptm/error.hpp"
#include "ptm/fit.hpp"
#include "ptm/lights.hpp"

namespace capturetest {

struct Photo {
    int w = 0, h = 0;
    std::vector<std::uint8_t> rgb;
    ptm::ImageView view() const { return ptm::ImageView::packed(rgb.data(), w, h, 3, ptm::SampleType::U8); }
};

inline Photo readPng(const std::string& path) {
    png_image img{};
    img.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&img, path.c_str())) throw ptm::Error("cannot read PNG", path);
    img.format = PNG_FORMAT_RGB;
    Photo p;
    p.w = int(img.width), p.h = int(img.height);
    p.rgb.resize(PNG_IMAGE_SIZE(img));
    if (!png_image_finish_read(&img, nullptr, p.rgb.data(), 0, nullptr)) throw ptm::Error("cannot decode PNG", path);
    return p;
}

/// <dir>/<name>.0.png … <name>.11.png
inline std::vector<Photo> readSet(const std::string& dir, const std::string& name) {
    std::vector<Photo> out;
    for (int i = 0; i < 12; ++i) out.push_back(readPng(dir + "/" + name + "." + std::to_string(i) + ".png"));
    return out;
}

struct ChromeLights {
    std::vector<ptm::Vec3> lights;
    std::vector<ptm::Highlight> highlights;
};

/// The lights of the captures, from the chrome sphere's highlights (root = the captures folder).
inline ChromeLights chromeLights(const std::string& root) {
    const auto photos = readSet(root + "/chrome", "chrome");
    const ptm::Circle c = ptm::circleFromMask(readPng(root + "/chrome/chrome.mask.png").view());
    ChromeLights out;
    for (const auto& p : photos) {
        out.highlights.push_back(ptm::findHighlight(p.view(), c));
        out.lights.push_back(out.highlights.back().light);
    }
    return out;
}

}  // namespace capturetest
#endif
