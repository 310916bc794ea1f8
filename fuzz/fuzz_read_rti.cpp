// SPDX-License-Identifier: Apache-2.0
// libFuzzer target for the HSH .rti reader: decodes or throws ptm::Error; a file that decodes is
// relit, its middle pixel row in every mode, and that row's normals computed.
#include <algorithm>
#include <cstddef>
#include <cstdint>

#include "ptm/error.hpp"
#include "ptm/rti.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    ptm::Exec exec;
    exec.threads = 1;
    try {
        const ptm::Rti rti = ptm::decodeRti({data, size}, "fuzz.rti");
        ptm::Rti row = rti;  // the middle row alone: plane by plane, one row of each
        row.height = 1;
        row.coeffs.clear();
        const std::size_t y = std::size_t(rti.height / 2), w = std::size_t(rti.width);
        for (int b = 0; b < rti.bands; ++b)
            for (int t = 0; t < rti.terms; ++t) {
                const float* src = rti.plane(b, t) + y * w;
                row.coeffs.insert(row.coeffs.end(), src, src + w);
            }
        for (const auto mode : {ptm::RelightMode::Default, ptm::RelightMode::DiffuseGain, ptm::RelightMode::Specular,
                                ptm::RelightMode::Normals}) {
            ptm::RelightParams params;
            params.mode = mode;
            ptm::relightFloat(row, {0.3f, -0.2f, 0.9f}, params, exec);
        }
        ptm::computeNormals(row, exec);
    } catch (const ptm::Error&) {
    }
    return 0;
}
