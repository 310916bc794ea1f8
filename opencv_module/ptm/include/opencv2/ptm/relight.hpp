// SPDX-License-Identifier: Apache-2.0
// This file is part of ptmkit's OpenCV module (cv::ptm).

#ifndef OPENCV_PTM_RELIGHT_HPP
#define OPENCV_PTM_RELIGHT_HPP

#include "opencv2/ptm/types.hpp"

namespace cv {
namespace ptm {

//! @addtogroup ptm
//! @{

/// Rendering modes of relight (those of RTIViewer).
enum RelightMode {
    RELIGHT_DEFAULT = 0,   ///< color · L(lu, lv) for LRGB, L_c(lu, lv) per channel for RGB
    RELIGHT_DIFFUSE_GAIN,  ///< Malzbender's diffuse gain @cite Malzbender2001 (RelightParams::gain)
    RELIGHT_SPECULAR,      ///< Blinn-Phong highlight from the per-pixel normal (kd, ks, exponent)
    RELIGHT_NORMALS,       ///< the normal map as a color image: B, G, R = (z + 1)/2, (y + 1)/2, (x + 1)/2
};

/// Parameters of the enhancement modes; every value must be finite, the exponent >= 0.
/// The constructor sets the defaults (OpenCV's Python generator cannot read member initialisers).
struct CV_EXPORTS_W_SIMPLE RelightParams {
    CV_WRAP RelightParams() : gain(2.0f), kd(0.4f), ks(0.7f), exponent(75.0f) {}
    CV_PROP_RW float gain;      ///< RELIGHT_DIFFUSE_GAIN: useful 1..10 (1 = no change); default 2
    CV_PROP_RW float kd;        ///< RELIGHT_SPECULAR: diffuse weight; default 0.4
    CV_PROP_RW float ks;        ///< RELIGHT_SPECULAR: specular weight; default 0.7
    CV_PROP_RW float exponent;  ///< RELIGHT_SPECULAR: Blinn-Phong exponent; default 75
};

/** @brief Renders a PTM under a light direction.

@param coeffs `CV_32FC(9)` or `CV_32FC(18)` coefficients (readPTM, fitPTM, synthesizePTM).
@param light light direction (x right, y up, z toward the camera); normalised here, must not be zero.
Lights below the horizon (z < 0) use the PTM paper's extrapolation.
@param dst the image, BGR, of the coefficients' size: `CV_8UC3` (values rounded from [0,1]·255) or
`CV_32FC3` (clamped to [0,1]) depending on `ddepth`.
@param mode a #RelightMode.
@param ddepth `CV_8U` (default) or `CV_32F`.
@param params parameters of the enhancement modes.
*/
CV_EXPORTS_W void relight(InputArray coeffs, const Vec3f& light, OutputArray dst, int mode = RELIGHT_DEFAULT,
                          int ddepth = CV_8U, const RelightParams& params = RelightParams());

/** @brief A PTM prepared for relighting many times (viewers, light sweeps, a GUI slider).

createRelighter converts the coefficients once to the core's planar layout (one contiguous plane
per coefficient, the renderer's fastest input), so each relight() costs what the core costs, without
the interleaved Mat layout's overhead. relight() is `const` and may be called from several threads at
once; it gives exactly cv::ptm::relight's bytes for the same arguments.
*/
class CV_EXPORTS_W Relighter : public Algorithm {
public:
    /** @brief Renders the prepared PTM under a light direction: the arguments and the result are
    those of cv::ptm::relight (without `coeffs`). */
    CV_WRAP virtual void relight(const Vec3f& light, OutputArray dst, int mode = RELIGHT_DEFAULT, int ddepth = CV_8U,
                                 const RelightParams& params = RelightParams()) const = 0;
};

/** @brief Prepares `coeffs` for repeated relighting (a copy: later changes to `coeffs` are not seen).

@param coeffs `CV_32FC(9)` or `CV_32FC(18)` coefficients (readPTM, fitPTM, synthesizePTM); any ROI.
*/
CV_EXPORTS_W Ptr<Relighter> createRelighter(InputArray coeffs);

/** @brief Per-pixel surface normals: the direction of the maximum of each pixel's polynomial.

For RGB PTMs the polynomial of the luminance 0.299 R + 0.587 G + 0.114 B is used. When the stationary
point is not a maximum inside the unit disc, the maximum on the unit circle is taken.

@param coeffs `CV_32FC(9)` or `CV_32FC(18)` coefficients.
@param normals `CV_32FC3` unit normals with channels (x, y, z) — not BGR: they are vectors,
x right, y up, z toward the camera.
*/
CV_EXPORTS_W void computeNormals(InputArray coeffs, OutputArray normals);

//! @}

}  // namespace ptm
}  // namespace cv

#endif  // OPENCV_PTM_RELIGHT_HPP
