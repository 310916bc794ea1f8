// SPDX-License-Identifier: Apache-2.0
#include "format/codec.hpp"
#include "ptm/file_io.hpp"

namespace ptm {

Ptm decodePtm(std::span<const std::uint8_t> bytes, const std::string& name, const Exec& exec) {
    const PtmHeader h = parsePtmHeader(bytes, name);  // validates every size against the file
    const std::uint64_t floats = std::uint64_t(h.width) * std::uint64_t(h.height) * std::uint64_t(planeCount(h.kind));
    Ptm out = detail::allocateOrRefuse([&] { return Ptm(h.width, h.height, h.kind); }, 4 * floats,
                                       "a " + std::to_string(h.width) + "x" + std::to_string(h.height) + " PTM", name);
    out.file = h.info;
    const auto payload = bytes.subspan(h.info.headerBytes);
    if (detail::isJpegFormat(h.info.format))
        detail::decodeJpegPayload(h, payload, name, out, exec);
    else
        detail::bytesToPlanes(h.info, payload.data(), detail::rawLayout(h), out, exec);
    return out;
}

Ptm readPtm(const std::string& path, const Exec& exec) { return decodePtm(readFileBytes(path), path, exec); }

}  // namespace ptm
