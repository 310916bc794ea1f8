// SPDX-License-Identifier: Apache-2.0
// `ptmkit info` of HSH .rti inputs (Universal RTI hemispherical harmonics), read by the core (ptm/rti.hpp).
#include <algorithm>
#include <cmath>

#include "reflectance.hpp"
#include "ptm/error.hpp"
#include "ptm/file_io.hpp"
#include "ptm/format.hpp"
#include "ptm/rti.hpp"

namespace ptmkit {
namespace {

std::string bandName(const ptm::Rti& r, int b) {
    static const char* rgb[] = {"R", "G", "B"};
    return r.bands == 3 ? rgb[b] : "band" + std::to_string(b);
}

}  // namespace

// The core has no header-only .rti reader, and decoding one is quick: --header-only decodes too.
ReportValue describeRtiFile(const std::string& path, bool) {
    const auto bytes = ptm::readFileBytes(path);
    const ptm::Rti r = ptm::decodeRti(bytes, path);
    ReportValue v = ReportValue::object();
    v.set("file", path);
    v.set("bytes", bytes.size());
    v.set("format", "HSH RTI");
    v.set("width", r.width);
    v.set("height", r.height);
    v.set("bands", r.bands);
    v.set("terms", r.terms);
    v.set("order", int(std::lround(std::sqrt(double(r.terms)))));
    // Each term's byte grid: value = byte / 255 * scale + bias.
    v.set("scale", ReportValue::arrayOf(r.scale));
    v.set("bias", ReportValue::arrayOf(r.bias));
    v.set("decoded", true);
    ReportValue& planes = v.set("planes", ReportValue::object());
    for (int b = 0; b < r.bands; ++b)
        for (int t = 0; t < r.terms; ++t)
            planes.set(bandName(r, b) + ".h" + std::to_string(t), planeStats(r.plane(b, t), r.pixelCount()));
    return v;
}

}  // namespace ptmkit
