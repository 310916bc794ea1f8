// SPDX-License-Identifier: Apache-2.0
#pragma once
// Internals of HSH .rti shared by the rti/ sources: the check every relight makes, and the parts
// of a file that writers other than encodeRti assemble themselves (the HSH fitter writes the pixel
// bytes it chose, never holding float coefficients).
#include <cstdint>
#include <span>
#include <vector>

#include "ptm/exec.hpp"
#include "ptm/model.hpp"

namespace ptm {
struct Rti;  // ptm/rti.hpp
}

namespace ptm::detail {

/// Throws ptm::Error unless `rti` can be relit: 1 or 3 bands of 1..9 terms, coefficients for
/// every pixel (relightFloat checks it in every mode before reading a plane).
void checkRelightableRti(const Rti& rti);

/// relightFloat of an Rti in the default mode, once the light and parameters are checked.
std::vector<float> relightRtiDefault(const Rti& rti, Vec3 light, const Exec& exec);

/// The bytes of an .rti before its pixels: the header, then each term's scale and bias as
/// floats. Checks the grid as encodeRti does (scale finite and ≥ 0, bias finite, every byte's
/// value within the file's coefficient bound), so the file reads back. Pixel p's bytes follow,
/// bands × terms of them at p · bands · terms (term fastest): value = byte / 255 · scale + bias.
std::vector<std::uint8_t> rtiPrefix(int width, int height, int bands, int terms, std::span<const float> scale,
                                    std::span<const float> bias);

/// The value at sorted position `position` (< values.size()) of `values`, as nth_element gives
/// it (the HSH fitter's clipped term ranges).
float valueAtPosition(std::span<const float> values, std::size_t position);

}  // namespace ptm::detail
