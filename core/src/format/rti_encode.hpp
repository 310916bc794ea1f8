// SPDX-License-Identifier: Apache-2.0
#pragma once
// Internal: the parts of an HSH .rti that writers other than encodeRti assemble themselves (the
// HSH fitter writes the pixel bytes it chose, never holding float coefficients).
#include <cstdint>
#include <span>
#include <vector>

namespace ptm::detail {

/// The bytes of an .rti before its pixels: the header, then each term's scale and bias as
/// floats. Checks the grid as encodeRti does (scale finite and ≥ 0, bias finite, every byte's
/// value within the file's coefficient bound), so the file reads back. Pixel p's bytes follow,
/// bands × terms of them at p · bands · terms (term fastest): value = byte / 255 · scale + bias.
std::vector<std::uint8_t> rtiPrefix(int width, int height, int bands, int terms, std::span<const float> scale,
                                    std::span<const float> bias);

}  // namespace ptm::detail
