// Test helper of the browser tests: makes synthetic bumpy PTMs and renders the CPU reference.
//   viewer_fixture make OUT.ptm WIDTH HEIGHT lrgb|rgb
//   viewer_fixture relight IN.ptm x,y,z default|diffuse-gain|specular|normals OUT.ppm
// The reference is core's ptm::relight8 on the PTM as read back from the file: the very path
// `ptmkit relight` uses, written as binary PPM so the test needs no image library.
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

namespace {

// A height field with bumps of several sizes, steep enough in places that the polynomial's
// maximum leaves the unit disc (exercising the normals' circle fallback).
double height(double x, double y) {
    constexpr double k = 2 * std::numbers::pi;
    return 2.5 * std::sin(k * x / 23) * std::sin(k * y / 17) + 6 * std::exp(-((x - 40) * (x - 40) + (y - 30) * (y - 30)) / 90) +
           1.2 * std::sin(k * (x + 2 * y) / 9);
}

ptm::Ptm makeBumpy(int w, int h, ptm::Kind kind) {
    ptm::Ptm p(w, h, kind);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            // Image y grows upward: the row index grows downward.
            const double gx = (height(x + 0.5, y) - height(x - 0.5, y)) * 0.35;
            const double gy = -(height(x, y + 0.5) - height(x, y - 0.5)) * 0.35;
            const double len = std::sqrt(gx * gx + gy * gy + 1);
            const double nu = -gx / len, nv = -gy / len, nw = 1 / len;
            // Lambert n.l with sqrt(1 - r^2) ~ 1 - r^2/2, a little brighter than 1 so clamping shows.
            const float a[6] = {float(-0.55 * nw), float(-0.45 * nw), float(0.3 * nu * nv), float(nu), float(nv),
                                float(1.15 * nw)};
            const float colour[3] = {float(0.25 + 0.7 * x / w), float(0.25 + 0.7 * y / h),
                                     float(0.5 + 0.3 * std::sin(x * 0.2))};
            if (kind == ptm::Kind::Lrgb) {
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
    std::fprintf(stderr, "usage: viewer_fixture make OUT.ptm W H lrgb|rgb\n"
                         "       viewer_fixture relight IN.ptm x,y,z MODE OUT.ppm\n");
    return 2;
}

}  // namespace

int main(int argc, char** argv) {
    try {
        const std::vector<std::string> a(argv + 1, argv + argc);
        if (a.size() == 5 && a[0] == "make") {
            const std::string kind = a[4];
            if (kind != "lrgb" && kind != "rgb") return usage();
            ptm::writePtm(a[1], makeBumpy(std::atoi(a[2].c_str()), std::atoi(a[3].c_str()),
                                          kind == "lrgb" ? ptm::Kind::Lrgb : ptm::Kind::Rgb));
            return 0;
        }
        if (a.size() == 5 && a[0] == "relight") {
            const ptm::Ptm p = ptm::readPtm(a[1]);
            ptm::RelightParams params;
            params.mode = parseMode(a[3]);
            writePpm(a[4], p.width(), p.height(), ptm::relight8(p, parseLight(a[2]), params).pixels);
            return 0;
        }
        return usage();
    } catch (const std::exception& e) {
        std::fprintf(stderr, "viewer_fixture: %s\n", e.what());
        return 1;
    }
}
