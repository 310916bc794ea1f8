// SPDX-License-Identifier: Apache-2.0
// libFuzzer target for the web RTI format's text parsers (info.json, .dzi, .tzi) from memory.
// The first byte picks the parser; an info.json that parses is then relit for one short row
// (its light weights: rbf/bilinear index its basis) and its normals taken. Anything but
// ptm::Error is a finding.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "ptm/error.hpp"
#include "ptm/web_rti.hpp"
#include "web/web_index.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    if (size < 1) return 0;
    const std::string_view text(reinterpret_cast<const char*>(data + 1), size - 1);
    try {
        switch (data[0] % 4) {
            case 0: {
                ptm::WebRti w;
                ptm::detail::parseWebInfo(text, "info.json", w);
                // A row of a few pixels stands for the planes (the parse allocated none).
                w.width = std::min(w.width, 4);
                w.height = 1;
                w.planes.assign(std::size_t(w.nplanes) * w.pixelCount(), 0.25f);
                float out[4 * 3];
                ptm::relightWebRows(w, {0.3f, -0.2f, 0.9f}, 0, 1, out);
                ptm::Exec exec;
                exec.threads = 1;
                ptm::computeNormals(w, exec);
                break;
            }
            case 1:
                ptm::detail::parseDzi(text, "plane_0.dzi");
                break;
            case 2:
                ptm::detail::parseTzi(text, "plane_0.tzi", 1 << 20, false);
                break;
            case 3:
                ptm::detail::parseTzi(text, "planes.tzi", 1 << 20, true, 3);
                break;
        }
    } catch (const ptm::Error&) {
    }
    return 0;
}
