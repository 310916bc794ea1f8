// SPDX-License-Identifier: Apache-2.0
// This file is part of ptmkit's OpenCV module (cv::ptm).

#ifndef OPENCV_PTM_FIT_HPP
#define OPENCV_PTM_FIT_HPP

#include "opencv2/ptm/types.hpp"

namespace cv {
namespace ptm {

//! @addtogroup ptm
//! @{

/** @brief Light geometry of fitPTM: lamps at finite distance (domes, hand-held lamps).

With `imageWidth` > 0, fitPTM's `lightDirs` are the lamps' positions (x right, y up, z toward the
camera, origin at the image centre, in the unit of `imageWidth`, e.g. mm, as relight's `.dome`
`positions3d`), and every pixel is fitted with its own light direction and the lamp's intensity
correction (d/d₀)², d₀² the lamps' mean squared distance from the image centre. The constructor sets
the defaults (OpenCV's Python generator cannot read member initialisers).
*/
struct CV_EXPORTS_W_SIMPLE FitParams {
    CV_WRAP FitParams() : imageWidth(0), planeHeight(0) {}
    /// Physical width of the images (between their left and right edges); 0 (default): distant
    /// lights, `lightDirs` are directions.
    CV_PROP_RW double imageWidth;
    /// z of the object plane (the pixels lie on it), in the same unit; default 0. Every lamp must be above it.
    CV_PROP_RW double planeHeight;
};

/** @brief Fits a PTM to photographs of a scene taken under known lights @cite Malzbender2001.

Per pixel, the biquadratic is fitted by linear least squares (the design matrix depends only on the
lights, so its pseudo-inverse is computed once). For LRGB, color and polynomial are the exact
optimum of the product model, the color scaled so that its largest component is 1 and L carries the
brightness (the core's bounded split: a dark pixel holds a small L, which 8-bit files quantise well).

@param images N >= 6 images of the same size and type: 8U, 16U or 32F, 1 or 3 channels (BGR).
@param lightDirs N×3 (or N×1 3-channel) `CV_32F` or `CV_64F`: row i is the light of image i (x right, y up,
z toward the camera, z > 0), normalised here; with `params.imageWidth` > 0 the lamp's position. The lights must be well
spread: not on one line or circle, no duplicates (else cv::Exception with the core's diagnosis).
@param coeffs output `CV_32FC(9)` (#PTM_LRGB) or `CV_32FC(18)` (#PTM_RGB) coefficients.
@param format #PTM_LRGB or #PTM_RGB. Gray images give a PTM whose B, G and R parts are equal.
@param params light geometry: with `params.imageWidth` > 0 `lightDirs` are lamp positions (FitParams);
a lamp at or below the object plane, or positions that leave some part of the image without a usable
light set, is a cv::Exception naming the light.
*/
CV_EXPORTS_W void fitPTM(InputArrayOfArrays images, InputArray lightDirs, OutputArray coeffs, int format = PTM_LRGB,
                         const FitParams& params = FitParams());

//! @}

}  // namespace ptm
}  // namespace cv

#endif  // OPENCV_PTM_FIT_HPP
