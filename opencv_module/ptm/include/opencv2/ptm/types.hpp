// SPDX-License-Identifier: Apache-2.0
// This file is part of ptmkit's OpenCV module (cv::ptm).

#ifndef OPENCV_PTM_TYPES_HPP
#define OPENCV_PTM_TYPES_HPP

#include "opencv2/core.hpp"

namespace cv {
namespace ptm {

//! @addtogroup ptm
//! @{

/// What each pixel of a PTM holds (the coefficient Mat's channel count follows from it).
enum PtmFormat {
    PTM_LRGB = 0,  ///< one luminance polynomial + an unscaled color: CV_32FC(9), a0..a5, B, G, R
    PTM_RGB = 1,   ///< one polynomial per color channel: CV_32FC(18), a0..a5 of B, of G, of R
};

//! @}

}  // namespace ptm
}  // namespace cv

#endif  // OPENCV_PTM_TYPES_HPP
