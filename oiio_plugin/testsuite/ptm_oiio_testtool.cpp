// SPDX-License-Identifier: Apache-2.0
// Helper of the plugin's black-box tests: makes the synthetic fixtures with the core's writer and
// renders the core's own results (the references the OIIO tools' output is compared with). It
// never goes through the plugin: references come straight from core, written by OIIO's PNG/EXR.
//
//   ptm_oiio_testtool fixtures <dir>                                  synthetic .ptm/.rti files, good and bad
//   ptm_oiio_testtool relight {<in.ptm|.rti> <x,y[,z]> <mode> <out>}   core relighting (uint8 PNG or float EXR)
//   ptm_oiio_testtool coeffs {<in.ptm> <out.exr>}                     core coefficients, named channels
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

#include "ptm/coeff_image.hpp"
#include "ptm/error.hpp"
#include "ptm/format.hpp"
#include "ptm/relight.hpp"
#include "ptm/rti.hpp"
#include "fixtures.hpp"

namespace fs = std::filesystem;
using namespace ptmkit::oiio_ptm::test;

namespace {

ptm::RelightMode parseMode(const std::string& s) {
    if (s == "default") return ptm::RelightMode::Default;
    if (s == "diffuse-gain") return ptm::RelightMode::DiffuseGain;
    if (s == "specular") return ptm::RelightMode::Specular;
    if (s == "normals") return ptm::RelightMode::Normals;
    throw ptm::Error("unknown mode '" + s + "'");
}

/// "x,y,z", or "x,y" with z = sqrt(1 - x^2 - y^2): what the plugin's ptm:light means.
ptm::Vec3 parseLight(const std::string& s) {
    ptm::Vec3 l;
    const int n = std::sscanf(s.c_str(), "%f,%f,%f", &l.x, &l.y, &l.z);
    if (n == 2)
        l.z = std::sqrt(1.0f - (l.x * l.x + l.y * l.y));
    else if (n != 3)
        throw ptm::Error("light must be x,y or x,y,z: " + s);
    return l;
}

void writeImage(const std::string& path, int w, int h, int channels, OIIO::TypeDesc type, const void* pixels,
                const std::vector<std::string>& names = {}) {
    auto out = OIIO::ImageOutput::create(path);
    if (!out) throw ptm::Error("no OIIO writer: " + OIIO::geterror(), path);
    OIIO::ImageSpec spec(w, h, channels, type);
    if (!names.empty()) spec.channelnames = names;
    if (!out->open(path, spec) || !out->write_image(type, pixels) || !out->close())
        throw ptm::Error(out->geterror(), path);
}

void relight(const std::string& in, const std::string& lightText, const std::string& modeText, const std::string& out) {
    const ptm::Vec3 light = parseLight(lightText);
    const bool asFloat = fs::path(out).extension() == ".exr";
    int w = 0, h = 0;
    std::vector<std::uint8_t> bytes;
    std::vector<float> floats;
    if (fs::path(in).extension() == ".rti") {
        const ptm::Rti r = ptm::readRti(in);
        w = r.width;
        h = r.height;
        if (asFloat)
            floats = ptm::relightFloat(r, light);
        else
            bytes = ptm::relight8(r, light).pixels;
    } else {
        const ptm::Ptm p = ptm::readPtm(in);
        w = p.width();
        h = p.height();
        ptm::RelightParams params;
        params.mode = parseMode(modeText);
        if (asFloat)
            floats = ptm::relightFloat(p, light, params);
        else
            bytes = ptm::relight8(p, light, params).pixels;
    }
    if (asFloat)
        writeImage(out, w, h, 3, OIIO::TypeFloat, floats.data());
    else
        writeImage(out, w, h, 3, OIIO::TypeUInt8, bytes.data());
}

void coeffs(const std::string& in, const std::string& out) {
    const ptm::Ptm p = ptm::readPtm(in);
    std::vector<float> pixels;
    pixels.reserve(p.pixelCount() * std::size_t(p.planes()));
    for (int y = 0; y < p.height(); ++y)
        for (int x = 0; x < p.width(); ++x)
            for (int k = 0; k < p.planes(); ++k) pixels.push_back(p.at(k, x, y));
    writeImage(out, p.width(), p.height(), p.planes(), OIIO::TypeFloat, pixels.data(),
               ptm::coeffChannelNames(p.kind()));
}

}  // namespace

int main(int argc, char** argv) {
    const std::vector<std::string> a(argv + 1, argv + argc);
    try {
        if (a.size() == 2 && a[0] == "fixtures") {
            makeFixtures(a[1]);
            return 0;
        }
        // Several jobs per run: each process start of an OIIO program costs about half a second.
        if (a.size() >= 5 && a.size() % 4 == 1 && a[0] == "relight") {
            for (std::size_t i = 1; i < a.size(); i += 4) relight(a[i], a[i + 1], a[i + 2], a[i + 3]);
            return 0;
        }
        if (a.size() >= 3 && a.size() % 2 == 1 && a[0] == "coeffs") {
            for (std::size_t i = 1; i < a.size(); i += 2) coeffs(a[i], a[i + 1]);
            return 0;
        }
    } catch (const std::exception& e) {
        std::cerr << "ptm_oiio_testtool: " << e.what() << "\n";
        return 1;
    }
    std::cerr << "usage: ptm_oiio_testtool fixtures <dir> | relight {<in> <x,y[,z]> <mode> <out.png|out.exr>} | "
                 "coeffs {<in.ptm> <out.exr>}\n";
    return 2;
}
