// This file is part of ptmkit's OpenCV module (cv::ptm).

#ifndef OPENCV_PTM_FIT_HPP
#define OPENCV_PTM_FIT_HPP

#include "opencv2/ptm/types.hpp"

namespace cv {
namespace ptm {

//! @addtogroup ptm
//! @{

/** @brief Fits a PTM to photographs of a scene taken under known lights @cite Malzbender2001.

Per pixel, the biquadratic is fitted by linear least squares (the design matrix depends only on the
lights, so its pseudo-inverse is computed once). For LRGB, color and polynomial are the exact
optimum of the product model, the color scaled so that the mean of L over the lights is 1.

@param images N >= 6 images of the same size and type: 8U, 16U or 32F, 1 or 3 channels (BGR).
@param lightDirs N×3 (or N×1 3-channel) `CV_32F` or `CV_64F`: row i is the light of image i (x right, y up,
z toward the camera, z > 0), normalised here. The lights must be well spread: not on one line or
circle, no duplicates (else cv::Exception with the core's diagnosis).
@param coeffs output `CV_32FC(9)` (#PTM_LRGB) or `CV_32FC(18)` (#PTM_RGB) coefficients.
@param format #PTM_LRGB or #PTM_RGB. Gray images give a PTM whose B, G and R parts are equal.
*/
CV_EXPORTS_W void fitPTM(InputArrayOfArrays images, InputArray lightDirs, OutputArray coeffs,
                         int format = PTM_LRGB);

//! @}

}  // namespace ptm
}  // namespace cv

#endif  // OPENCV_PTM_FIT_HPP
