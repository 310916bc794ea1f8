// SPDX-License-Identifier: Apache-2.0
// libFuzzer target for coefficient images (EXR or TIFF; the input's magic picks the extension) read
// as the ptmkit tool reads them: OpenImageIO through the tool's own bridge (tools/ptmkit/oiio_bridge,
// from a temporary file: the bridge reads paths), then the core's channel matching (findCoeffChannels,
// else findRtiChannels) and, for a PTM, one row relit in every mode and its normals. Must end in a
// clean error or a relit row.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>

#include "ptm/coeff_image.hpp"
#include "ptm/error.hpp"
#include "ptm/relight.hpp"
#include "ptmkit_oiio_bridge.h"

namespace {

void relightOneRow(const ptmkit_oiio_image& img, const ptm::CoeffChannels& found) {
    const ptm::CoeffView all =
        ptm::CoeffView::interleaved(img.pixels, img.width, img.height, found.kind, img.channels,
                                    std::ptrdiff_t(img.width) * img.channels, found.order.data());
    const ptm::CoeffView row = ptm::sliceRows(all, img.height / 2, img.height / 2 + 1);
    std::vector<float> out(std::size_t(img.width) * 3);
    const ptm::RgbBuffer<float> buf{out.data(), std::ptrdiff_t(out.size())};
    ptm::Exec exec;
    exec.threads = 1;
    for (const auto mode : {ptm::RelightMode::Default, ptm::RelightMode::DiffuseGain, ptm::RelightMode::Specular,
                            ptm::RelightMode::Normals}) {
        ptm::RelightParams params;
        params.mode = mode;
        ptm::relight(row, {0.3f, -0.2f, 0.9f}, params, buf, exec);
    }
    ptm::computeNormals(row, buf, exec);
}

}  // namespace

// One thread for OpenImageIO and OpenEXR: no pool started per input.
extern "C" int LLVMFuzzerInitialize(int*, char***) {
    OIIO::attribute("threads", 1);
    OIIO::attribute("exr_threads", 1);
    return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const bool exr = size >= 4 && data[0] == 0x76 && data[1] == 0x2f && data[2] == 0x31 && data[3] == 0x01;
    static const std::string base = "/tmp/ptmkit_fuzz_coeff_" + std::to_string(getpid());
    const std::string path = base + (exr ? ".exr" : ".tif");
    if (std::FILE* f = std::fopen(path.c_str(), "wb")) {
        std::fwrite(data, 1, size, f);
        std::fclose(f);
    } else {
        return 0;
    }
    ptmkit_oiio_image img;
    char error[512];
    // The tool's cap on a coefficient image's values, scaled down to what a fuzz input can hold.
    if (ptmkit_oiio_read(path.c_str(), std::size_t(1) << 24, &img, error, sizeof error) == 0) {
        std::vector<std::string> names(img.channel_names, img.channel_names + img.channels);
        try {
            // The tool refuses non-finite coefficients before relighting (tools/ptmkit/inputs.cpp).
            const std::size_t n = std::size_t(img.width) * std::size_t(img.height) * std::size_t(img.channels);
            if (std::all_of(img.pixels, img.pixels + n, [](float v) { return std::isfinite(v); })) {
                try {
                    relightOneRow(img, ptm::findCoeffChannels(names));
                } catch (const ptm::Error&) {
                    ptm::findRtiChannels(names);
                }
            }
        } catch (const ptm::Error&) {
        }
        ptmkit_oiio_free_image(&img);
    }
    std::remove(path.c_str());
    return 0;
}
