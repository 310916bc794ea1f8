// SPDX-License-Identifier: Apache-2.0
// ptmkit apply-map MAP INPUT -o OUT: applies a synthesis map (from `ptmkit synth --map`) to another
// image of the example's size (normal map, albedo photo, coefficient image) or to a PTM.
#include <algorithm>
#include <cctype>
#include <cstring>
#include <string>

#include "cli.hpp"
#include "file_plan.hpp"
#include "image_load.hpp"
#include "image_save.hpp"
#include "inputs.hpp"
#include "oiio_module.hpp"
#include "ptm/error.hpp"
#include "ptm/format.hpp"
#include "ptm/synth.hpp"

namespace ptmkit {
namespace {

std::string lowerExtension(const std::string& path) {
    const auto dot = path.rfind('.');
    std::string e = dot == std::string::npos ? "" : path.substr(dot);
    std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    return e;
}

// Any image as floats: EXR/TIFF through OpenImageIO (all channels kept), others (PNG, PFM, ...) through the photo
// loader (8-bit /255, 16-bit /65535). `bits` gets the integer depth (0 for float sources).
FloatImage readAnyImage(const std::string& path, int& bits) {
    const std::string e = lowerExtension(path);
    if (e == ".exr" || e == ".tif" || e == ".tiff") {
        bits = 0;
        return oiio::readImage(path);
    }
    const Image img = loadImage(path);
    FloatImage f{img.width,    img.height,
                 img.channels, std::vector<float>(std::size_t(img.width) * img.height * img.channels),
                 {},           {}};
    for (std::size_t i = 0; i < f.pixels.size(); ++i) {
        if (img.type == ptm::SampleType::U8)
            f.pixels[i] = img.bytes[i] / 255.0f;
        else if (img.type == ptm::SampleType::U16) {
            std::uint16_t v;
            std::memcpy(&v, img.bytes.data() + 2 * i, 2);
            f.pixels[i] = v / 65535.0f;
        } else {
            std::memcpy(&f.pixels[i], img.bytes.data() + 4 * i, 4);
        }
    }
    bits = img.type == ptm::SampleType::U8 ? 8 : img.type == ptm::SampleType::U16 ? 16 : 0;
    return f;
}

// The per-pixel map written by `synth --map`: channels source.x, source.y (, weight).
ptm::SynthesisMap readMap(const std::string& path, int exampleW, int exampleH) {
    int bits = 0;
    const FloatImage img = readAnyImage(path, bits);
    if (bits != 0 || img.channels < 2)
        throw ptm::Error("a synthesis map is a float image with channels source.x, source.y (from ptmkit synth --map)",
                         path);
    // synth records the example's size (EXR/TIFF keep it, PFM has no attributes): a map only
    // rearranges images of that size.
    const std::string inputSize = std::to_string(exampleW) + "x" + std::to_string(exampleH);
    if (auto e = img.attributes.find("ptm:synth.example"); e != img.attributes.end() && e->second != inputSize)
        throw UsageError("the map '" + path + "' was made from a " + e->second + " example; the input is " + inputSize);
    // EXR stores channels sorted by name: find them by name when the file has names.
    int cx = 0, cy = 1;
    for (int c = 0; c < int(img.channelNames.size()); ++c) {
        if (img.channelNames[std::size_t(c)] == "source.x") cx = c;
        if (img.channelNames[std::size_t(c)] == "source.y") cy = c;
    }
    ptm::SynthesisMap m;
    m.width = img.width;
    m.height = img.height;
    m.exampleWidth = exampleW;
    m.exampleHeight = exampleH;
    const std::size_t n = std::size_t(img.width) * img.height;
    m.sourceX.resize(n);
    m.sourceY.resize(n);
    m.weight.assign(n, 1.0f);
    for (std::size_t i = 0; i < n; ++i) {
        const float x = img.pixels[i * img.channels + cx], y = img.pixels[i * img.channels + cy];
        if (!(x >= 0 && y >= 0 && x < float(exampleW) && y < float(exampleH)) || x != float(int(x)) ||
            y != float(int(y)))
            throw ptm::Error("pixel (" + std::to_string(i % img.width) + ", " + std::to_string(i / img.width) +
                                 ") holds source (" + std::to_string(x) + ", " + std::to_string(y) +
                                 "), not a pixel of the " + std::to_string(exampleW) + "x" + std::to_string(exampleH) +
                                 " input",
                             path);
        m.sourceX[i] = int(x);
        m.sourceY[i] = int(y);
    }
    return m;
}

int runApplyMap(const Args& args) {
    args.expectPositionals(2, "a MAP and an INPUT");
    const std::string mapPath = args.positionals()[0], in = args.positionals()[1], out = args.require("out");
    const bool ptmInput = lowerExtension(in) == ".ptm";
    FilePlan files;
    files.input(mapPath, "MAP");
    files.input(in, "INPUT");
    files.output(out, "-o", ptmInput ? kPtmOutput : kImageOutput);
    files.check();
    const ptm::Exec exec = makeExec(args);
    if (ptmInput) {
        const ptm::Ptm example = loadPtm(in, args);
        const ptm::Ptm result =
            ptm::applySynthesisMap(readMap(mapPath, example.width(), example.height()), example, exec);
        savePtm(out, result);
        return 0;
    }
    int bits = 0;
    const FloatImage img = readAnyImage(in, bits);
    const ptm::SynthesisMap m = readMap(mapPath, img.width, img.height);
    FloatImage result{
        m.width,          m.height,
        img.channels,     ptm::applySynthesisMap(m, img.pixels, img.width, img.height, img.channels, exec),
        img.channelNames, img.attributes};
    writeImage(out, result, bits == 16 ? 16 : 8);
    return 0;
}

Command makeApplyMapCommand() {
    return {"apply-map",
            "apply a synthesis map to another image of the example's size (normal map, albedo) or a PTM",
            "ptmkit apply-map MAP INPUT -o OUT\n\n"
            "MAP is the float image written by `ptmkit synth --map` (per output pixel the example pixel it came\n"
            "from). INPUT is any image of the example's size (PNG/JPEG/TIFF/EXR/PFM, any channel count for\n"
            "EXR/TIFF) or a .ptm; OUT gets the same pixels rearranged like the synthesis. 16-bit inputs stay\n"
            "16-bit in PNG output; floats stay floats in EXR/TIFF/PFM.",
            {{"out", true, "output image or PTM", "OUT", 'o'}},
            runApplyMap};
}

}  // namespace

PTMKIT_COMMAND(makeApplyMapCommand)

}  // namespace ptmkit
