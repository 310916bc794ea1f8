// SPDX-License-Identifier: Apache-2.0
// photo_io's fallback for formats it does not decode: any image OpenImageIO reads, as floats
// (1 or 3 channels), through the bridge module dlopen()ed on first use.
#include "ptm/photo_io.hpp"

#include "oiio_module.hpp"
#include "ptm/error.hpp"

namespace ptmkit {
namespace {

std::unique_ptr<ptm::photo_io::ImageReader> openWithOiio(const std::string& path) {
    FloatImage f = oiio::readImage(path);
    if (f.channels < 1) throw ptm::Error("image has no channels", path);
    const int c = f.channels >= 3 ? 3 : 1;
    std::vector<std::uint8_t> bytes(std::size_t(f.width) * f.height * c * 4);
    auto* out = reinterpret_cast<float*>(bytes.data());
    for (std::size_t p = 0; p < std::size_t(f.width) * f.height; ++p)
        for (int k = 0; k < c; ++k) out[p * c + k] = f.pixels[p * f.channels + k];
    return ptm::photo_io::memoryReader(path, f.width, f.height, c, ptm::SampleType::F32, std::move(bytes));
}

// Installed at start-up, like the commands' registration (cli.hpp): every command's photos see it.
[[maybe_unused]] const bool installed = (ptm::photo_io::setFallbackOpener(openWithOiio), true);

}  // namespace
}  // namespace ptmkit
