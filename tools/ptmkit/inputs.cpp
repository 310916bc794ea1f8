// SPDX-License-Identifier: Apache-2.0
#include "inputs.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>

#include "oiio_module.hpp"
#include "ptm/error.hpp"
#include "ptm/coeff_image.hpp"
#include "ptm/format.hpp"
#include "ptm/web_rti.hpp"

namespace ptmkit {

InputType inputTypeFor(const std::string& path) {
    if (ptm::isWebRtiPath(path)) return InputType::Web;
    const std::string ext = fileExtension(path);
    if (ext == "ptm") return InputType::Ptm;
    if (ext == "rti") return InputType::Rti;
    if (ext == "exr" || ext == "tif" || ext == "tiff") return InputType::Coefficients;
    throw UsageError("'" + path +
                     "': unsupported input type (use .ptm, .rti, a coefficient .exr/.tif, or a web RTI folder)");
}

FloatImage toCoefficientImage(const ptm::Ptm& p) {
    FloatImage img;
    img.width = p.width();
    img.height = p.height();
    img.channels = p.planes();
    img.channelNames = ptm::coeffChannelNames(p.kind());
    img.pixels.resize(p.pixelCount() * std::size_t(img.channels));
    for (int c = 0; c < img.channels; ++c) {
        const float* plane = p.plane(c);
        for (std::size_t i = 0; i < p.pixelCount(); ++i) img.pixels[i * img.channels + c] = plane[i];
    }
    img.attributes = p.attributes;
    img.attributes["ptm:kind"] = p.kind() == ptm::PtmFormat::Lrgb ? "LRGB" : "RGB";
    return img;
}

ptm::Ptm fromCoefficientImage(const FloatImage& img, const std::string& path) {
    ptm::CoeffChannels found;
    try {
        // Readers may reorder channels (OpenEXR stores them sorted by name): match by name.
        found = ptm::findCoeffChannels(img.channelNames);
        if (auto k = img.attributes.find("ptm:kind");
            k != img.attributes.end() && k->second != (found.kind == ptm::PtmFormat::Lrgb ? "LRGB" : "RGB"))
            throw ptm::Error("attribute ptm:kind says " + k->second + " but the channels hold " +
                             (found.kind == ptm::PtmFormat::Lrgb ? "LRGB" : "RGB") + " coefficients");
    } catch (const ptm::Error& e) {
        throw ptm::Error("not a coefficient image: " + std::string(e.what()), path);
    }
    const ptm::PtmFormat kind = found.kind;
    const std::vector<int>& source = found.order;
    ptm::Ptm out(img.width, img.height, kind);
    for (int p = 0; p < out.planes(); ++p) {
        float* plane = out.plane(p);
        for (std::size_t i = 0; i < out.pixelCount(); ++i) {
            const float v = img.pixels[i * img.channels + source[p]];
            if (!std::isfinite(v))
                throw ptm::Error("channel " + img.channelNames[std::size_t(source[p])] +
                                     " holds a non-finite value at pixel (" + std::to_string(i % img.width) + ", " +
                                     std::to_string(i / img.width) + ")",
                                 path);
            plane[i] = v;
        }
    }
    for (const auto& [key, value] : img.attributes)
        if (key.rfind("ptm:", 0) == 0 && key != "ptm:kind") out.attributes[key] = value;
    return out;
}

ptm::Ptm loadPtm(const std::string& path, const Args& args) {
    switch (inputTypeFor(path)) {
        case InputType::Ptm:
            return ptm::readPtm(path, makeExec(args));
        case InputType::Coefficients:
            return fromCoefficientImage(oiio::readImage(path), path);
        case InputType::Web: {
            ptm::WebRti web = ptm::readWebRti(path, makeExec(args));
            if (ptm::webIsPtm(web)) return ptm::webToPtm(web);
            throw UsageError("'" + path + "': this " + ptm::webTypeName(web.type) + " " +
                             ptm::webColourspaceName(web.colourspace) + " web RTI is not a PTM (use: ptmkit convert " +
                             path + " out.ptm, a least-squares refit)");
        }
        case InputType::Rti:
            break;
    }
    throw UsageError("'" + path + "': an HSH .rti file is not a PTM (use: ptmkit convert " + path + " out.ptm)");
}

bool isHshInput(const std::string& path) {
    const InputType t = inputTypeFor(path);
    return t == InputType::Rti || (t == InputType::Web && ptm::webIsRti(ptm::readWebRtiInfo(path)));
}

ptm::Rti loadRti(const std::string& path, const Args& args) {
    if (inputTypeFor(path) == InputType::Web) return ptm::webToRti(ptm::readWebRti(path, makeExec(args)));
    return ptm::readRti(path);
}

namespace {
// A coefficient image must read back (fromCoefficientImage refuses non-finite values): check
// before anything reaches the disk, naming the channel and the first bad pixel.
void checkFiniteCoefficients(const ptm::Ptm& p, const std::string& path) {
    const auto names = ptm::coeffChannelNames(p.kind());
    for (int c = 0; c < p.planes(); ++c) {
        const float* plane = p.plane(c);
        for (std::size_t i = 0; i < p.pixelCount(); ++i)
            if (!std::isfinite(plane[i]))
                throw ptm::Error("plane " + std::to_string(c) + " (channel " + names[std::size_t(c)] +
                                     ") holds a non-finite value at pixel (" + std::to_string(i % p.width()) + ", " +
                                     std::to_string(i / p.width()) + "): nothing written",
                                 path);
    }
}
}  // namespace

void savePtm(const std::string& path, const ptm::Ptm& p, const ptm::WriteParams& options) {
    if (fileExtension(path) == "ptm") return ptm::writePtm(path, p, options);
    checkFiniteCoefficients(p, path);
    writeImage(path, toCoefficientImage(p));
}

void checkOutputFolder(const std::string& path) {
    const auto slash = path.find_last_of('/');
    if (slash == std::string::npos) return;
    const std::string dir = slash == 0 ? "/" : path.substr(0, slash);
    struct stat st {};
    if (stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
        throw ptm::Error("cannot write here: the folder " + dir + " does not exist", path);
}

}  // namespace ptmkit
