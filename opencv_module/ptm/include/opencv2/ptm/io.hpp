// SPDX-License-Identifier: Apache-2.0
// This file is part of ptmkit's OpenCV module (cv::ptm).

#ifndef OPENCV_PTM_IO_HPP
#define OPENCV_PTM_IO_HPP

#include "opencv2/ptm/types.hpp"

namespace cv {
namespace ptm {

//! @addtogroup ptm
//! @{

/// The .ptm file variant writePTM produces.
enum PtmFileFormat {
    PTM_FILE_AUTO = 0,       ///< PTM_FORMAT_LRGB for CV_32FC(9) coefficients, PTM_FORMAT_RGB for CV_32FC(18)
    PTM_FILE_LRGB = 1,       ///< uncompressed LRGB (9 bytes per pixel); needs CV_32FC(9)
    PTM_FILE_RGB = 2,        ///< uncompressed RGB (18 bytes per pixel); needs CV_32FC(18)
    PTM_FILE_JPEG_LRGB = 3,  ///< JPEG-compressed LRGB planes (quality `jpegQuality`); needs CV_32FC(9)
};

/** @brief Reads an HP .ptm file (PTM_1.0/1.1/1.2: RGB, LRGB, JPEG_LRGB, JPEG_RGB).

LUM, LUT and JPEG-LS files are rejected as unsupported (cv::Exception naming the format), as by the core.

@param path file name.
@return the coefficients, top row first, in float units: `CV_32FC(9)` (a0..a5, B, G, R) for LRGB
files, `CV_32FC(18)` (a0..a5 of B, of G, of R) for RGB files.

Unlike cv::imread, a file that cannot be read raises cv::Exception (code `cv::Error::StsError`) naming
the file and the problem ("tablet.ptm: scale line: expected 6 numbers, found 5").
*/
CV_EXPORTS_W Mat readPTM(const String& path);

/** @brief Writes coefficients to a .ptm file.

Scale and bias are chosen per coefficient from the data so the 8-bit quantisation error is smallest.
The file is written atomically (a temporary file in the same folder, then a rename).

@param path file name.
@param coeffs `CV_32FC(9)` or `CV_32FC(18)` coefficients, as returned by readPTM or fitPTM.
@param fileFormat a #PtmFileFormat matching the coefficients' layout.
@param jpegQuality 1..100, for PTM_FILE_JPEG_LRGB.
Unlike cv::imwrite, which returns false, every failure (bad arguments, a file that cannot be written)
raises cv::Exception naming the file and the problem; there is no result to check.
*/
CV_EXPORTS_W void writePTM(const String& path, InputArray coeffs, int fileFormat = PTM_FILE_AUTO, int jpegQuality = 95);

//! @}

}  // namespace ptm
}  // namespace cv

#endif  // OPENCV_PTM_IO_HPP
