// SPDX-License-Identifier: Apache-2.0
// PFM float images (what `ptmkit synth --map` and relight write for floats): "PF" (RGB) or "Pf"
// (gray), width height, scale (negative = little-endian), rows stored bottom-up.
#include <algorithm>
#include <bit>
#include <cctype>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "codecs.hpp"
#include "ptm/error.hpp"

namespace ptm::photo_io::detail {

std::unique_ptr<ImageReader> openPfm(Input in) {
    const std::string& path = in.path;
    std::vector<std::uint8_t> file(std::size_t(in.size));  // the input's own size: what it holds
    if (std::fread(file.data(), 1, file.size(), in.file.get()) != file.size())
        throw ptm::Error("cannot read the PFM file", path);
    std::size_t pos = 0;
    auto token = [&]() {
        while (pos < file.size() && std::isspace(file[pos])) ++pos;
        const std::size_t start = pos;
        while (pos < file.size() && !std::isspace(file[pos]) && pos - start < 32) ++pos;
        return std::string(file.begin() + long(start), file.begin() + long(pos));
    };
    const std::string magic = token();
    if (magic != "PF" && magic != "Pf") throw ptm::Error("not a PFM file (PF/Pf)", path);
    const std::string ws = token(), hs = token(), scale = token();
    char* end = nullptr;
    const long w = std::strtol(ws.c_str(), &end, 10);
    const bool wOk = *end == 0;
    const long h = std::strtol(hs.c_str(), &end, 10);
    const double sc = std::strtod(scale.c_str(), nullptr);
    if (!wOk || *end != 0 || w < 1 || h < 1 || w > 65536 || h > 65536 || sc == 0.0)
        throw ptm::Error("bad PFM header", path);
    ++pos;  // the single whitespace before the samples
    const int c = magic == "PF" ? 3 : 1;
    const std::size_t rowBytes = std::size_t(w) * std::size_t(c) * 4;
    if (pos > file.size() || (file.size() - pos) / rowBytes < std::size_t(h))
        throw ptm::Error("truncated PFM data", path);
    std::vector<std::uint8_t> bytes(rowBytes * std::size_t(h));
    const bool swap = (sc < 0) != (std::endian::native == std::endian::little);
    for (long y = 0; y < h; ++y) {
        std::uint8_t* dst = bytes.data() + std::size_t(h - 1 - y) * rowBytes;  // stored bottom-up
        std::memcpy(dst, file.data() + pos + std::size_t(y) * rowBytes, rowBytes);
        if (swap)
            for (std::size_t i = 0; i < rowBytes; i += 4) std::reverse(dst + i, dst + i + 4);
    }
    return memoryReader(path, int(w), int(h), c, ptm::SampleType::F32, std::move(bytes));
}

}  // namespace ptm::photo_io::detail
