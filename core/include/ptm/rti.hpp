// SPDX-License-Identifier: Apache-2.0
#pragma once
/// @file rti.hpp
/// Reading, writing and relighting HSH .rti files (Universal RTI, hemispherical harmonics).
/// Fitting them from photos: ptm/hsh_fit.hpp.

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "ptm/exec.hpp"
#include "ptm/image.hpp"
#include "ptm/model.hpp"
#include "ptm/relight.hpp"

namespace ptm {

/// An HSH RTI image: per pixel, `bands` colour bands (3: R, G, B; 1: gray) of `terms` hemispherical
/// harmonics coefficients (1, 4 or 9). Coefficients are floats, value = byte/255 * scale + bias;
/// relit bands are in [0, 1]. Storage is planar, rows top-first.
struct Rti {
    int width = 0, height = 0, bands = 0, terms = 0;
    /// Plane (band b, term t) holds width*height floats at coeffs[(b * terms + t) * width * height].
    std::vector<float> coeffs;
    /// Per term: the byte grid of the file (value = byte/255 * scale + bias), as read, or as
    /// chosen by the HSH fitter. Empty: writeRti chooses each term's min/max range.
    std::vector<float> scale, bias;

    std::size_t pixelCount() const noexcept { return std::size_t(width) * std::size_t(height); }
    const float* plane(int band, int term) const noexcept {
        return coeffs.data() + std::size_t(band * terms + term) * pixelCount();
    }
    /// Coefficient `term` of `band` at pixel (x, y), y = 0 the top row.
    float at(int band, int term, int x, int y) const noexcept {
        return plane(band, term)[std::size_t(y) * std::size_t(width) + std::size_t(x)];
    }
};

/// Decodes an .rti held in memory: '#' comment lines, then "3" (HSH), "width height bands",
/// "terms basis elementSize" (elementSize 1), terms float32 LE scales, terms biases, then per
/// pixel per band per term one byte, rows top to bottom. Sizes are validated against the
/// buffer before allocating; throws ptm::Error naming `name` and the problem.
Rti decodeRti(std::span<const std::uint8_t> bytes, const std::string& name = "<memory>");
/// Reads and decodes an .rti file.
Rti readRti(const std::string& path);

/// The file bytes of `rti`: "#HSH1.2", "3", "width height bands", "terms 2 1", the scales and biases
/// (float32 LE), then per pixel per band per term one byte, rows top first — what decodeRti and
/// RTIViewer read. Coefficients are rounded to the nearest step of rti.scale/rti.bias (or of
/// each term's min/max range when those are empty). Throws ptm::Error for a malformed Rti
/// (sizes, terms other than 1/4/9, bands other than 1 or 3, non-finite values); the bytes are decoded
/// again and checked before they are returned.
std::vector<std::uint8_t> encodeRti(const Rti& rti);
/// encodeRti written atomically (temporary file + rename: never a half-written file).
void writeRti(const std::string& path, const Rti& rti);

/// The 9 HSH basis functions H0..H8 for a light direction (normalised first; a light below
/// the horizon is treated as on it, cos(theta) clamped to [0, 1]).
std::array<float, 9> hshBasis(Vec3 light);

/// Per-pixel unit surface normals, w*h*3 floats (x right, y up the image, z towards the viewer),
/// top row first: the least-squares Lambertian normal of the pixel's function (bands summed),
/// sampled under 64 lights spread over the hemisphere — one 3 x terms matrix times the
/// coefficients. Black pixels get (0, 0, 1).
std::vector<float> computeNormals(const Rti& rti, const Exec& exec = {});

/// Relit image in `params.mode` (docs/relighting.md, "HSH .rti images"), w*h*3 floats (R, G, B),
/// top row first, clamped to [0, 1] after the mode's arithmetic (a 1-band file repeats its band in
/// R, G, B). Default: each band clamp(sum_t value_t * H_t, 0, 1). DiffuseGain: per band
/// g*f(l) + (1-g)*T(l), T the tangent plane of f over (lu, lv) at the computeNormals normal.
/// Specular: kd*f_c(l) + ks*max(0, n.H)^e * Y(l), H the Blinn-Phong half vector of l and the viewer
/// (0, 0, 1), Y the luminance of the bands. Normals: (n + 1) / 2. Throws ptm::Error for bad
/// parameters, a zero or non-finite light or a malformed Rti.
std::vector<float> relightFloat(const Rti& rti, Vec3 light, const RelightParams& params = {}, const Exec& exec = {});
/// The 8-bit image of relightFloat: float * 255 rounded half up.
Image8 relight8(const Rti& rti, Vec3 light, const RelightParams& params = {}, const Exec& exec = {});

}  // namespace ptm
