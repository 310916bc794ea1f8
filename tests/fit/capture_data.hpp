// SPDX-License-Identifier: Apache-2.0
#pragma once
// The shared real captures (../shared/data/captures) for the fitting suites: PNG photos decoded
// with ptmkit::photo_io, and the 12 lights found on the chrome sphere.
#ifdef PTMKIT_TEST_HAVE_PHOTO_IO
#include <cstring>
#include <string>
#include <vector>

#include "ptm/error.hpp"
#include "ptm/fit.hpp"
#include "ptm/lights.hpp"
#include "ptm/photo_io/reader.hpp"

namespace ptm::test {

struct Photo {
    int w = 0, h = 0;
    std::vector<std::uint8_t> rgb;
    ptm::ImageView view() const { return ptm::ImageView::packed(rgb.data(), w, h, 3, ptm::SampleType::U8); }
};

/// An 8-bit photo as packed RGB (gray expanded), as every capture photo and mask is.
inline Photo readPng(const std::string& path) {
    const ptm::photo_io::Image img = ptm::photo_io::loadImage(path);
    if (img.type != ptm::SampleType::U8) throw ptm::Error("expected an 8-bit photo", path);
    Photo p;
    p.w = img.width, p.h = img.height;
    p.rgb.resize(std::size_t(p.w) * p.h * 3);
    for (std::size_t q = 0; q < std::size_t(p.w) * p.h; ++q)
        for (int k = 0; k < 3; ++k) p.rgb[q * 3 + k] = img.bytes[q * img.channels + (img.channels == 3 ? k : 0)];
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

}  // namespace ptm::test
#endif
