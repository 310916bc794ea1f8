// SPDX-License-Identifier: Apache-2.0
// `ptmkit info` of web RTI folders (relight / OpenLIME), read by the core (ptm/web_rti.hpp).
#include <filesystem>

#include "reflectance.hpp"
#include "ptm/web_rti.hpp"

namespace ptmkit {

ReportValue describeWebRti(const std::string& path, bool headerOnly, const Args& args) {
    const ptm::WebRti w = headerOnly ? ptm::readWebRtiInfo(path) : ptm::readWebRti(path, makeExec(args));
    namespace fs = std::filesystem;
    const fs::path dir = fs::is_directory(path) ? fs::path(path) : fs::path(path).parent_path();
    std::uintmax_t bytes = 0;
    for (const auto& e : fs::recursive_directory_iterator(dir))
        if (e.is_regular_file()) bytes += e.file_size();
    ReportValue v = ReportValue::object();
    v.set("file", path);
    v.set("bytes", std::size_t(bytes));
    v.set("format", "web RTI");
    v.set("layout", ptm::webLayoutName(w.layout));
    v.set("width", w.width);
    v.set("height", w.height);
    v.set("type", ptm::webTypeName(w.type));
    v.set("colorspace", ptm::webColourspaceName(w.colourspace));
    v.set("nplanes", w.nplanes);
    v.set("jpegs", w.jpegCount());
    v.set("lights", int(w.lights.size() / 3));
    if (w.quality > 0) v.set("quality", w.quality);
    v.set("stores", ptm::webIsPtm(w) ? "a PTM" : ptm::webIsRti(w) ? "an HSH RTI" : "its own basis");
    v.set("scale", ReportValue::arrayOf(w.scale));
    v.set("bias", ReportValue::arrayOf(w.bias));
    v.set("decoded", !headerOnly);
    if (!headerOnly) {
        ReportValue& planes = v.set("planes", ReportValue::object());
        for (int p = 0; p < w.nplanes; ++p)
            planes.set("plane" + std::to_string(p), planeStats(w.plane(p), w.pixelCount()));
    }
    return v;
}

}  // namespace ptmkit
