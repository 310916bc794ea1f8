// SPDX-License-Identifier: Apache-2.0
#pragma once
/// @file coeff_image.hpp
/// Coefficient images: a PTM seen as an ordinary float image with one named channel per
/// coefficient plane, in the core's float units (file value / 255). This is the layout the
/// OIIO plugin reads and writes (`ptm:output=coefficients`), so a PTM can travel through EXR
/// or TIFF and back without losing its relighting.
///
/// Channel names: LRGB `a0 a1 a2 a3 a4 a5 R G B`; RGB `R.a0 .. R.a5 G.a0 .. G.a5 B.a0 .. B.a5`;
/// HSH RTI (read only) `R.h0 .. R.h8 G.h0 .. B.h8`.

#include <cstddef>
#include <string>
#include <vector>

#include "ptm/model.hpp"

namespace ptm {

/// The channel names of a coefficient image of `kind`, in plane order (planeCount(kind) names).
std::vector<std::string> coeffChannelNames(PtmFormat kind);

/// Where the planes of a PTM sit among an image's channels.
struct CoeffChannels {
    PtmFormat kind = PtmFormat::Lrgb;
    std::vector<int> order;  ///< order[p] = index of the channel holding plane p
};

/// Finds the coefficient planes among the channels named `names`:
///  - by name, when every name of coeffChannelNames(Rgb) (tried first) or of
///    coeffChannelNames(Lrgb) is present, in any order; other channels (alpha...) are ignored;
///  - by position, when no channel has a coefficient name and there are exactly 9 (LRGB) or
///    18 (RGB) channels.
/// Anything else throws ptm::Error (field "channels"): a partial match names the first missing
/// channel (guessing would silently swap planes), other counts say what is expected.
CoeffChannels findCoeffChannels(const std::vector<std::string>& names);

/// A view of rows [y0, y1) of `v` (same planes and strides). Throws ptm::Error when the range
/// is empty or outside 0..height.
CoeffView sliceRows(const CoeffView& v, int y0, int y1);

/// Copies rows [y0, y1) of `ptm` into an interleaved float buffer: pixel x of row y0 + r is at
/// out[r * rowStride + x * planes() + p] for plane p. Throws ptm::Error for an empty PTM, a
/// row range outside 0..height or rowStride < width * planes().
void interleaveRows(const Ptm& ptm, int y0, int y1, float* out, std::ptrdiff_t rowStride);

/// The same for any planar float data: `planes` planes of width x height floats, one after the
/// other (Ptm::data(), Rti::coeffs); out[r * rowStride + x * planes + p].
void interleavePlanarRows(const float* planar, int planes, int width, int height, int y0, int y1, float* out,
                          std::ptrdiff_t rowStride);

/// Channel names of an HSH RTI coefficient image (Rti::coeffs order, band-major):
/// "R.h0" .. "R.h<terms-1>", "G.h0" .., "B.h0" ... Throws ptm::Error unless bands is 3.
std::vector<std::string> rtiChannelNames(int bands, int terms);

/// Where the planes of a 3-band HSH coefficient image are: terms = channels / 3 (4 or 9), and
/// order[p] = the channel of plane p (Rti::coeffs order). Channels named as rtiChannelNames (any
/// order) or, when none of those names is present, taken in that order. Throws ptm::Error (field
/// "channels") for another channel count or a partial match (naming the first missing channel).
struct RtiChannels {
    int terms = 0;
    std::vector<int> order;
};
RtiChannels findRtiChannels(const std::vector<std::string>& names);

/// Copies every row of `src` into `dst` starting at row y0 (the inverse of interleaveRows when
/// `src` is an interleaved view). Throws ptm::Error unless src has dst's kind and width and
/// its rows fit.
void copyRows(const CoeffView& src, Ptm& dst, int y0);

}  // namespace ptm
