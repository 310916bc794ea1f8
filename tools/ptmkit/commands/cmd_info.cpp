// SPDX-License-Identifier: Apache-2.0
// ptmkit info FILE [--json] [--header-only]: what a reflectance file holds, after decoding all of it.
#include <cstdio>
#include <limits>

#include "cli.hpp"
#include "inputs.hpp"
#include "reflectance.hpp"
#include "report.hpp"
#include "ptm/coeff_image.hpp"
#include "ptm/error.hpp"
#include "ptm/file_io.hpp"
#include "ptm/format.hpp"

namespace ptmkit {
namespace {

const char* kindName(ptm::Kind k) { return k == ptm::Kind::Lrgb ? "LRGB" : "RGB"; }

void addHeader(ReportValue& r, const ptm::PtmHeader& h) {
    r.set("version", h.info.version);
    r.set("format", ptm::fileFormatName(h.info.format));
    r.set("width", h.width);
    r.set("height", h.height);
    r.set("kind", kindName(h.kind));
    r.set("header_bytes", h.info.headerBytes);
    r.set("scale", ReportValue::arrayOf(h.info.scale));
    r.set("bias", ReportValue::arrayOf(h.info.bias));
    if (!h.order.empty()) {  // JPEG variants
        r.set("jpeg_quality", h.info.jpegQuality);
        ReportValue& j = r.set("jpeg_planes", ReportValue::object());
        j.set("rank", ReportValue::arrayOf(h.order));
        j.set("transform", ReportValue::arrayOf(h.transform));
        j.set("reference", ReportValue::arrayOf(h.reference));
        j.set("compressed_bytes", ReportValue::arrayOf(h.compressedSize));
        j.set("side_bytes", ReportValue::arrayOf(h.sideSize));
    }
}

// Per-plane ranges of a decoded PTM: the quick check that a file decoded to something sane.
void addPlanes(ReportValue& r, const ptm::Ptm& p) {
    const auto names = ptm::coeffChannelNames(p.kind());
    ReportValue& planes = r.set("planes", ReportValue::object());
    for (int i = 0; i < p.planes(); ++i) planes.set(names[std::size_t(i)], planeStats(p.plane(i), p.pixelCount()));
}

void addAttributes(ReportValue& r, const std::map<std::string, std::string>& attributes) {
    if (attributes.empty()) return;
    ReportValue& a = r.set("attributes", ReportValue::object());
    for (const auto& [k, v] : attributes) a.set(k, v);
}

ReportValue describePtmFile(const std::string& path, bool headerOnly, const Args& args) {
    ReportValue r = ReportValue::object();
    r.set("file", path);
    if (headerOnly) {
        const ptm::PtmHeader h = ptm::readPtmHeader(path);
        r.set("bytes", h.info.fileBytes);
        addHeader(r, h);
        r.set("decoded", false);
        return r;
    }
    const auto bytes = ptm::readFileBytes(path);
    const ptm::PtmHeader h = ptm::parsePtmHeader(bytes, path);
    const ptm::Ptm p = ptm::decodePtm(bytes, path, makeExec(args));
    r.set("bytes", bytes.size());
    addHeader(r, h);
    r.set("decoded", true);
    addAttributes(r, p.attributes);
    addPlanes(r, p);
    return r;
}

ReportValue describeCoefficientImage(const std::string& path, bool headerOnly, const Args& args) {
    if (headerOnly) throw UsageError("--header-only applies to .ptm, .rti and web RTI inputs, not '" + path + "'");
    const ptm::Ptm p = loadPtm(path, args);
    ReportValue r = ReportValue::object();
    r.set("file", path);
    r.set("format", "coefficient image");
    r.set("width", p.width());
    r.set("height", p.height());
    r.set("kind", kindName(p.kind()));
    r.set("decoded", true);
    addAttributes(r, p.attributes);
    addPlanes(r, p);
    return r;
}

int runInfo(const Args& args) {
    args.expectPositionals(1, "one FILE");
    const std::string path = args.positionals()[0];
    const bool headerOnly = args.has("header-only");
    ReportValue r;
    switch (inputTypeFor(path)) {
        case InputType::Ptm:
            r = describePtmFile(path, headerOnly, args);
            break;
        case InputType::Rti:
            r = describeRtiFile(path, headerOnly);
            break;
        case InputType::Coefficients:
            r = describeCoefficientImage(path, headerOnly, args);
            break;
        case InputType::Web:
            r = describeWebRti(path, headerOnly, args);
            break;
    }
    if (args.has("json"))
        std::printf("%s\n", r.json().c_str());
    else
        std::printf("%s", r.text().c_str());
    return 0;
}

Command makeInfoCommand() {
    return {"info",
            "describe a .ptm, HSH .rti, coefficient image or web RTI folder (decodes it all: exit 1 if anything is "
            "invalid)",
            "ptmkit info FILE [--json] [--header-only]\n\n"
            "Prints version, format, size, kind, scale/bias, JPEG quality and plane ranks, attributes, and\n"
            "the range of every coefficient plane. --header-only reads the header alone (fast).",
            {{"json", false, "print JSON instead of text"},
             {"header-only", false, "parse and check the header only; do not decode the payload"}},
            runInfo};
}

}  // namespace

PTMKIT_COMMAND(makeInfoCommand)

}  // namespace ptmkit
