// SPDX-License-Identifier: Apache-2.0
// libFuzzer target: any input must decode or throw ptm::Error (anything else is a finding;
// ASan/UBSan report memory and undefined-behaviour errors). A file that decodes is relit, one
// pixel row in every mode, and that row's normals computed: what a viewer does next.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "ptm/error.hpp"
#include "ptm/format.hpp"
#include "ptm/relight.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    ptm::Exec exec;
    exec.threads = 1;  // no thread start-up per input
    try {
        const ptm::Ptm p = ptm::decodePtm({data, size}, "fuzz.ptm", exec);
        ptm::CoeffView row = ptm::CoeffView::of(p);
        const int y = row.height / 2;
        for (auto& b : row.base)
            if (b) b += std::ptrdiff_t(y) * row.rowStride;
        row.height = 1;
        std::vector<float> out(std::size_t(row.width) * 3);
        const ptm::RgbBuffer<float> buf{out.data(), std::ptrdiff_t(out.size())};
        for (const auto mode : {ptm::RelightMode::Default, ptm::RelightMode::DiffuseGain, ptm::RelightMode::Specular,
                                ptm::RelightMode::Normals}) {
            ptm::RelightParams params;
            params.mode = mode;
            ptm::relight(row, {0.3f, -0.2f, 0.9f}, params, buf, exec);
        }
        ptm::computeNormals(row, buf, exec);
    } catch (const ptm::Error&) {
    }
    return 0;
}
