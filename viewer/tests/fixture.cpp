// SPDX-License-Identifier: Apache-2.0
// Test helper of the browser tests: makes synthetic bumpy PTMs and HSH .rti files and renders the
// CPU reference.
//   viewer_fixture make OUT.ptm WIDTH HEIGHT lrgb|rgb
//   viewer_fixture make OUT.rti WIDTH HEIGHT hsh-BANDSxTERMS   (bands 1 or 3, terms 1, 4 or 9)
//   viewer_fixture relight IN.ptm|IN.rti x,y,z default|diffuse-gain|specular|normals OUT.ppm
// The reference is core's ptm::relight8 / ptm::relight8 on the image as read back from the
// file: the very path `ptmkit relight` uses, written as binary PPM so the test needs no image
// library.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <numbers>
#include <string>
#include <vector>

#include "ptm/error.hpp"
#include "ptm/file_io.hpp"
#include "ptm/format.hpp"
#include "ptm/relight.hpp"
#include "ptm/rti.hpp"

namespace {

// A height field with bumps of several sizes, steep enough in places that the polynomial's
// maximum leaves the unit disc (exercising the normals' circle fallback).
double height(double x, double y) {
    constexpr double k = 2 * std::numbers::pi;
    return 2.5 * std::sin(k * x / 23) * std::sin(k * y / 17) +
           6 * std::exp(-((x - 40) * (x - 40) + (y - 30) * (y - 30)) / 90) + 1.2 * std::sin(k * (x + 2 * y) / 9);
}

// The relief's unit normal at pixel (x, y). Image y grows upward: the row index grows downward.
struct Normal {
    double u, v, w;
};
Normal reliefNormal(int x, int y) {
    const double gx = (height(x + 0.5, y) - height(x - 0.5, y)) * 0.35;
    const double gy = -(height(x, y + 0.5) - height(x, y - 0.5)) * 0.35;
    const double len = std::sqrt(gx * gx + gy * gy + 1);
    return {-gx / len, -gy / len, 1 / len};
}

ptm::Ptm makeBumpy(int w, int h, ptm::PtmFormat kind) {
    ptm::Ptm p(w, h, kind);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const auto [nu, nv, nw] = reliefNormal(x, y);
            // Lambert n.l with sqrt(1 - r^2) ~ 1 - r^2/2, a little brighter than 1 so clamping shows.
            const float a[6] = {float(-0.55 * nw), float(-0.45 * nw), float(0.3 * nu * nv),
                                float(nu),         float(nv),         float(1.15 * nw)};
            const float colour[3] = {float(0.25 + 0.7 * x / w), float(0.25 + 0.7 * y / h),
                                     float(0.5 + 0.3 * std::sin(x * 0.2))};
            if (kind == ptm::PtmFormat::Lrgb) {
                for (int i = 0; i < 6; ++i) p.at(ptm::lrgbCoeffPlane(i), x, y) = a[i];
                for (int c = 0; c < 3; ++c) p.at(ptm::lrgbColourPlane(c), x, y) = colour[c];
            } else {
                for (int c = 0; c < 3; ++c)
                    for (int i = 0; i < 6; ++i)  // per-channel tilt: not an LRGB PTM in disguise
                        p.at(ptm::rgbCoeffPlane(c, i), x, y) = colour[c] * a[i] + (i == 3 ? 0.1f * float(c - 1) : 0.0f);
            }
        }
    return p;
}

// An HSH image of the same relief: each band a smooth function of the normal with every term
// used (tilt in H1/H3, its cross terms in H4..H8), a per-band tint and tilt, bright enough in
// places to clamp. Written on the writer's own per-term byte ranges.
ptm::Rti makeBumpyHsh(int w, int h, int bands, int terms) {
    ptm::Rti r;
    r.width = w, r.height = h, r.bands = bands, r.terms = terms;
    r.coeffs.assign(r.pixelCount() * std::size_t(bands) * std::size_t(terms), 0.0f);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const auto [nu, nv, nw] = reliefNormal(x, y);
            for (int b = 0; b < bands; ++b) {
                const double tint = bands == 1 ? 0.8 : (b == 0 ? 0.3 + 0.7 * x / w : b == 1 ? 0.3 + 0.7 * y / h : 0.6);
                const double c[9] = {2.2 * tint,
                                     1.1 * nu + 0.1 * (b - 1),
                                     0.5 * nw * tint,
                                     1.1 * nv,
                                     0.4 * (nu * nu - nv * nv),
                                     0.6 * nu * nw,
                                     -0.15 * tint,
                                     0.6 * nv * nw,
                                     0.8 * nu * nv};
                for (int t = 0; t < terms; ++t)
                    r.coeffs[std::size_t(b * terms + t) * r.pixelCount() + std::size_t(y) * w + x] = float(c[t]);
            }
        }
    return r;
}

bool endsWith(const std::string& s, const std::string& tail) {
    return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

ptm::Vec3 parseLight(const std::string& s) {
    ptm::Vec3 v;
    if (std::sscanf(s.c_str(), "%f,%f,%f", &v.x, &v.y, &v.z) != 3) throw ptm::Error("light must be x,y,z: " + s);
    return v;
}

ptm::RelightMode parseMode(const std::string& s) {
    if (s == "default") return ptm::RelightMode::Default;
    if (s == "diffuse-gain") return ptm::RelightMode::DiffuseGain;
    if (s == "specular") return ptm::RelightMode::Specular;
    if (s == "normals") return ptm::RelightMode::Normals;
    throw ptm::Error("unknown mode " + s);
}

void writePpm(const std::string& path, int w, int h, const std::vector<std::uint8_t>& rgb) {
    const std::string head = "P6\n" + std::to_string(w) + " " + std::to_string(h) + "\n255\n";
    std::vector<std::uint8_t> bytes(head.begin(), head.end());
    bytes.insert(bytes.end(), rgb.begin(), rgb.end());
    ptm::writeFileAtomically(path, bytes);
}

int usage() {
    std::fprintf(stderr,
                 "usage: viewer_fixture make OUT.ptm W H lrgb|rgb\n"
                 "       viewer_fixture make OUT.rti W H hsh-BANDSxTERMS (e.g. hsh-3x9, hsh-1x4)\n"
                 "       viewer_fixture relight IN.ptm|IN.rti x,y,z MODE OUT.ppm\n");
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        const std::vector<std::string> a(argv + 1, argv + argc);
        if (a.size() == 5 && a[0] == "make") {
            const std::string kind = a[4];
            int bands = 0, terms = 0;
            if (std::sscanf(kind.c_str(), "hsh-%dx%d", &bands, &terms) == 2) {
                ptm::writeRti(a[1], makeBumpyHsh(std::atoi(a[2].c_str()), std::atoi(a[3].c_str()), bands, terms));
                return 0;
            }
            if (kind != "lrgb" && kind != "rgb") return usage();
            ptm::writePtm(a[1], makeBumpy(std::atoi(a[2].c_str()), std::atoi(a[3].c_str()),
                                          kind == "lrgb" ? ptm::PtmFormat::Lrgb : ptm::PtmFormat::Rgb));
            return 0;
        }
        if (a.size() == 5 && a[0] == "relight") {
            ptm::RelightParams params;
            params.mode = parseMode(a[3]);
            if (endsWith(a[1], ".rti")) {
                const ptm::Rti r = ptm::readRti(a[1]);
                writePpm(a[4], r.width, r.height, ptm::relight8(r, parseLight(a[2]), params).pixels);
                return 0;
            }
            const ptm::Ptm p = ptm::readPtm(a[1]);
            writePpm(a[4], p.width(), p.height(), ptm::relight8(p, parseLight(a[2]), params).pixels);
            return 0;
        }
        return usage();
    } catch (const std::exception& e) {
        std::fprintf(stderr, "viewer_fixture: %s\n", e.what());
        return 1;
    }
}
