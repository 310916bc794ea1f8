// SPDX-License-Identifier: Apache-2.0
// This file is part of ptmkit's OpenCV module (cv::ptm).

#ifndef OPENCV_PTM_LIGHTS_HPP
#define OPENCV_PTM_LIGHTS_HPP

#include <vector>

#include "opencv2/ptm/types.hpp"

namespace cv {
namespace ptm {

//! @addtogroup ptm
//! @{

/** @brief Estimates light directions from photographs of a mirror (chrome) sphere.

The sphere's circle is the mask's centroid and area. In each photo the specular highlight inside
the circle is located (the brightest compact blob) and the light is the mirror reflection of the
viewing direction there (orthographic camera looking along -z).

@param sphereImages N photos of the sphere under the N lights (8U, 16U or 32F; 1 or 3 channels),
all of the same size and type.
@param sphereMask `CV_8UC1` mask of the sphere (non-zero inside, a disc), of the photos' size.
@param lightDirs output N×3 `CV_32F` unit light directions, row i for photo i.

A photo without a usable highlight (too little contrast, a blob too large for a point light,
a direction below the horizon) raises cv::Exception naming the photo and the reason.
*/
CV_EXPORTS_W void estimateLightsFromSphere(InputArrayOfArrays sphereImages, InputArray sphereMask,
                                           OutputArray lightDirs);

/** @brief Reads a `.lp` light-position file (a count N, then N lines `filename x y z`).

Names may contain spaces, decimal commas are accepted, and Windows paths are resolved by base name
in the .lp file's folder.

@param path the .lp file.
@param imageFiles the resolved paths of the N photos (they must exist).
@param lightDirs N×3 `CV_32F` unit light directions, row i for imageFiles[i].
*/
CV_EXPORTS_W void readLightPositions(const String& path, CV_OUT std::vector<String>& imageFiles, OutputArray lightDirs);

//! @}

}  // namespace ptm
}  // namespace cv

#endif  // OPENCV_PTM_LIGHTS_HPP
