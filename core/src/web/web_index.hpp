// SPDX-License-Identifier: Apache-2.0
#pragma once
// The web format's text files parsed from memory (the reader reads them from the folder; the
// fuzzer feeds them directly). Each throws ptm::Error naming `file` and the field.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "ptm/web_rti.hpp"

namespace ptm::detail {

/// info.json into `out`'s facts (sizes, type, colourspace, planes' scale/bias, basis); planes left empty.
void parseWebInfo(std::string_view text, const std::string& file, WebRti& out);

/// The attributes of a .dzi (Deep Zoom XML) that the reader uses.
struct DziIndex {
    std::string format;
    int tileSize = 0, overlap = 0, width = 0, height = 0;
};
DziIndex parseDzi(std::string_view text, const std::string& file);

/// A .tzi (tarzoom JSON index): the pyramid and the tiles' byte offsets in its .tzb of
/// `tzbBytes`, checked: one offset per tile (times `stride` when interleaved) plus one,
/// in increasing order, none beyond the .tzb; an interleaved index's stride at least `minStride`.
struct TziIndex {
    int tileSize = 0, overlap = 0, width = 0, height = 0, levels = 0, stride = 1;
    std::vector<std::uint64_t> offsets;
};
TziIndex parseTzi(std::string_view text, const std::string& file, std::uint64_t tzbBytes, bool interleaved,
                  int minStride = 1);

}  // namespace ptm::detail
