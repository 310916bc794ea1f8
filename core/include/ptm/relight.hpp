// SPDX-License-Identifier: Apache-2.0
#pragma once
/// @file relight.hpp
/// Rendering a PTM for a light direction, RTIViewer's enhancement modes, normals.
/// Formulas and conventions: docs/relighting.md.

#include <cstddef>
#include <cstdint>
#include <vector>

#include "ptm/exec.hpp"
#include "ptm/image.hpp"
#include "ptm/model.hpp"

namespace ptm {

enum class RelightMode {
    Default,      ///< colour * L(lu, lv)  (LRGB) or L_c(lu, lv) (RGB)
    DiffuseGain,  ///< Malzbender 2001 diffuse gain, parameter `gain`
    Specular,     ///< Blinn-Phong highlight from the normal: (kd*colour + ks*max(0,n.H)^e) * L
    Normals,      ///< (n + 1) / 2 as RGB (the light is validated but otherwise ignored)
};

/// Parameters of the enhancement modes; every value must be finite (else ptm::Error, field
/// "gain", "kd", "ks" or "exponent"); the exponent must be >= 0.
struct RelightParams {
    RelightMode mode = RelightMode::Default;
    float gain = 2.0f;       ///< diffuse gain, useful 1..10 (1 = no change)
    float kd = 0.4f;         ///< specular mode: diffuse weight
    float ks = 0.7f;         ///< specular mode: specular weight
    float exponent = 75.0f;  ///< specular mode: Blinn-Phong exponent
};

/// Where relit pixels go: interleaved 3-channel rows, top row first.
template <class T>
struct RgbBuffer {
    T* data = nullptr;
    std::ptrdiff_t rowStride = 0;  ///< in elements (T), >= 3 * width
    bool bgr = false;              ///< write B,G,R instead of R,G,B (OpenCV)
};

/// A light's position in the polynomial's (lu, lv) plane.
struct LightUV {
    float lu = 0, lv = 0;
};

/// The (lu, lv) a light direction maps to: the normalised light's x and y; below the horizon
/// (z < 0) the PTM paper's extrapolation (lu, lv) = normalise(x, y) * (1 - z), which leaves the
/// unit disc continuously at z = 0. Straight down (x = y = 0, z < 0) has no azimuth; it is
/// defined as the limit along +x: (lu, lv) = (2, 0). Throws ptm::Error (field "light") for a
/// zero or non-finite light.
LightUV lightToUV(Vec3 light);

/// L(lu, lv) = a0 lu^2 + a1 lv^2 + a2 lu lv + a3 lu + a4 lv + a5.
float evalPolynomial(const float a[6], float lu, float lv);

/// Relights into floats, clamped to [0, 1]. Throws ptm::Error for a bad light, parameters,
/// view (size < 1, missing plane) or output buffer (null, rowStride < 3 * width), and
/// ptm::Cancelled when exec.progress asks to stop.
void relight(const CoeffView& coeffs, Vec3 light, const RelightParams& params, RgbBuffer<float> out,
             const Exec& exec = {});
/// Relights into 8-bit: floor(clamp01(value) * 255 + 0.5), clamped after the multiply by colour.
void relight(const CoeffView& coeffs, Vec3 light, const RelightParams& params, RgbBuffer<std::uint8_t> out,
             const Exec& exec = {});

/// Convenience: relit 8-bit RGB image of a Ptm, the size of the Ptm.
Image8 relight8(const Ptm& ptm, Vec3 light, const RelightParams& params = {}, const Exec& exec = {});
/// Convenience: relit float RGB image, w*h*3 floats.
std::vector<float> relightFloat(const Ptm& ptm, Vec3 light, const RelightParams& params = {}, const Exec& exec = {});

/// Per-pixel surface normal, lambertianNormal of L (for RGB PTMs, of the luminance
/// 0.299 R + 0.587 G + 0.114 B polynomial). Writes x,y,z floats per pixel (z,y,x when bgr).
void computeNormals(const CoeffView& coeffs, RgbBuffer<float> out, const Exec& exec = {});
std::vector<float> computeNormals(const Ptm& ptm, const Exec& exec = {});

/// The normal of one luminance polynomial a[0..5] (float units): n = (lu0, lv0, sqrt(1 - lu0^2 - lv0^2))
/// where (lu0, lv0) maximises L over the unit disc. The stationary point is used when it is a
/// maximum inside the disc; otherwise the maximum on the unit circle. A constant or non-finite
/// polynomial gives (0, 0, 1).
Vec3 polynomialNormal(const float a[6]);

/// The surface normal of one luminance polynomial, as computeNormals and the enhancement modes
/// use it: the least-squares Lambertian normal of L over the lights of a dome (400 directions,
/// elevations 20°..80°) that face it, iterated from polynomialNormal (at most 5 times, until the
/// facing set stops changing). The polynomial's peak is systematically too flat on Lambertian
/// reliefs (the biquadratic cannot follow cos θ); this fit is not (docs/relighting.md).
Vec3 lambertianNormal(const float a[6]);

}  // namespace ptm
