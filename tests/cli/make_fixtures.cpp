// SPDX-License-Identifier: Apache-2.0
// Writes the small PTMs the ptmkit end-to-end tests run on, into the folder given as argv[1]:
//   dome.ptm      LRGB 20x16: L = -0.5u² - 0.5v² + a3·u + a4·v + 0.8 (a3, a4 vary across the image,
//                 so the peak of L sits at (a3, a4): a known normal and albedo), a colour ramp
//   dome_rgb.ptm  RGB 20x16: per channel a scaled copy of the same polynomial
//   odd.ptm       LRGB 18x10 (a width JPEG PTMs cannot have)
//   texture.ptm   LRGB 64x64: a field of bumps (tilted peaks a3, a4) with colour spots, aperiodic
//                 enough that synthesis has real choices (example of the synth/apply-map tests)
//   capture/      texture.ptm photographed: photo_<i>.ppm (P6) relit at 16 lights, and lights.lp
//                 naming them (what samples/fit_ptm fits back)
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>
#include <vector>

#include "ptm/error.hpp"
#include "ptm/format.hpp"
#include "ptm/lights.hpp"
#include "ptm/model.hpp"
#include "ptm/relight.hpp"

namespace {

void fillDome(ptm::Ptm& p) {
    for (int y = 0; y < p.height(); ++y)
        for (int x = 0; x < p.width(); ++x) {
            const float a3 = 0.6f * (float(x) / float(p.width() - 1) - 0.5f);
            const float a4 = 0.6f * (0.5f - float(y) / float(p.height() - 1));  // y up
            const float coeffs[6] = {-0.5f, -0.5f, 0.0f, a3, a4, 0.8f};
            const float colour[3] = {0.2f + 0.6f * float(x) / float(p.width() - 1), 0.5f,
                                     0.9f - 0.6f * float(y) / float(p.height() - 1)};
            if (p.kind() == ptm::PtmFormat::Lrgb) {
                for (int i = 0; i < 6; ++i) p.at(ptm::lrgbCoeffPlane(i), x, y) = coeffs[i];
                for (int c = 0; c < 3; ++c) p.at(ptm::lrgbColourPlane(c), x, y) = colour[c];
            } else {
                for (int c = 0; c < 3; ++c)
                    for (int i = 0; i < 6; ++i) p.at(ptm::rgbCoeffPlane(c, i), x, y) = colour[c] * coeffs[i];
            }
        }
}

// Deterministic pseudo-random bumps: sums of incommensurate sines, so no two blocks repeat.
void fillTexture(ptm::Ptm& p) {
    for (int y = 0; y < p.height(); ++y)
        for (int x = 0; x < p.width(); ++x) {
            const float fx = float(x), fy = float(y);
            const float hx = 0.5f * std::sin(0.71f * fx + 1.3f * std::sin(0.23f * fy));
            const float hy = 0.5f * std::cos(0.53f * fy + 1.7f * std::sin(0.31f * fx));
            const float spot =
                0.5f + 0.5f * std::sin(0.37f * fx * 0.9f + 0.41f * fy + std::sin(0.13f * fx * fy * 0.1f));
            const float coeffs[6] = {-0.4f, -0.4f, 0.1f * hx * hy, 0.6f * hx, 0.6f * hy, 0.7f + 0.2f * spot};
            const float colour[3] = {0.3f + 0.5f * spot, 0.5f, 0.8f - 0.4f * spot};
            for (int i = 0; i < 6; ++i) p.at(ptm::lrgbCoeffPlane(i), x, y) = coeffs[i];
            for (int c = 0; c < 3; ++c) p.at(ptm::lrgbColourPlane(c), x, y) = colour[c];
        }
}

void make(const std::string& path, int w, int h, ptm::PtmFormat kind) {
    ptm::Ptm p(w, h, kind);
    fillDome(p);
    ptm::writePtm(path, p);
}

// 16 lights on three rings (elevations 30°, 50°, 70°), each photo the PTM relit to 8 bits.
void photograph(const ptm::Ptm& p, const std::string& dir) {
    std::filesystem::create_directories(dir);
    std::vector<ptm::LightEntry> entries;
    for (int i = 0; i < 16; ++i) {
        const double elev = (30.0 + 20.0 * (i % 3)) * M_PI / 180, az = i * 2.399963229728653;
        const ptm::Vec3 l{float(std::cos(elev) * std::cos(az)), float(std::cos(elev) * std::sin(az)),
                          float(std::sin(elev))};
        const std::vector<std::uint8_t> rgb = ptm::relight8(p, l).pixels;
        const std::string name = "photo_" + std::to_string(i) + ".ppm";
        std::FILE* f = std::fopen((dir + "/" + name).c_str(), "wb");
        if (!f) throw ptm::Error("cannot write", dir + "/" + name);
        std::fprintf(f, "P6\n%d %d\n255\n", p.width(), p.height());
        const bool ok = std::fwrite(rgb.data(), 1, rgb.size(), f) == rgb.size();
        if (std::fclose(f) != 0 || !ok) throw ptm::Error("cannot write", dir + "/" + name);
        entries.push_back({name, "", l});
    }
    ptm::writeLp(dir + "/lights.lp", entries);
}

}  // namespace

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: make_fixtures DIR\n");
        return 2;
    }
    const std::string dir = argv[1];
    try {
        make(dir + "/dome.ptm", 20, 16, ptm::PtmFormat::Lrgb);
        make(dir + "/dome_rgb.ptm", 20, 16, ptm::PtmFormat::Rgb);
        make(dir + "/odd.ptm", 18, 10, ptm::PtmFormat::Lrgb);
        ptm::Ptm texture(64, 64, ptm::PtmFormat::Lrgb);
        fillTexture(texture);
        ptm::writePtm(dir + "/texture.ptm", texture);
        photograph(texture, dir + "/capture");
    } catch (const std::exception& e) {
        std::fprintf(stderr, "make_fixtures: %s\n", e.what());
        return 1;
    }
    return 0;
}
