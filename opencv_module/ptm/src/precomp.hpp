// SPDX-License-Identifier: Apache-2.0
// Private to the module: the conversions between cv::Mat and ptmkit core types, and the one
// place core errors become cv::Exception. Every function of the module is "check arguments,
// convert, one call into core, convert back".
#pragma once

#include <utility>
#include <vector>

#include "opencv2/core.hpp"
#include "opencv2/ptm.hpp"
#include "ptm/error.hpp"
#include "ptm/exec.hpp"
#include "ptm/fit.hpp"
#include "ptm/model.hpp"

namespace cv {
namespace ptm {

// Inside cv::ptm, "ptm::" would name this namespace: the core is always spelled core::.
namespace core = ::ptm;

namespace detail {

/// Where a call into core came from, so a translated error names the module function.
struct Where {
    const char* func;
    const char* file;
    int line;
};
#define CV_PTM_HERE (::cv::ptm::detail::Where{CV_Func, __FILE__, __LINE__})

/// Runs f(); a core::Error it throws becomes cv::Exception(StsError, the core's message).
template <class F>
auto callCore(const Where& where, F&& f) -> decltype(f()) {
    try {
        return std::forward<F>(f)();
    } catch (const core::Error& e) {
        cv::error(cv::Error::StsError, e.what(), where.func, where.file, where.line);
    }
}

/// Checks that `coeffs` is a non-empty 2-D CV_32FC(9) or CV_32FC(18) Mat; returns its PtmFormat.
core::PtmFormat coeffFormat(const Mat& coeffs, const char* name);
/// A no-copy view of a coefficient Mat (any ROI): Mat channel c holds core plane planeOfChannel(c).
core::CoeffView coeffView(const Mat& coeffs, const char* name);
/// The core plane held by Mat channel c (the color parts are BGR in Mats, RGB in core). The
/// permutation is its own inverse: it also gives the Mat channel of core plane c.
int planeOfChannel(core::PtmFormat kind, int c);
/// Copies a core PTM into dst as CV_32FC(9) / CV_32FC(18) with the Mat channel order.
void toMat(const core::Ptm& ptm, OutputArray dst);

/// N×3 CV_32F (or N×1 / 1×N CV_32FC3) light directions, as given (the core normalises them).
std::vector<core::Vec3> lightsFromMat(InputArray lightDirs, const char* name);
/// A view of an 8U/16U/32F, 1- or 3-channel BGR image (any ROI).
core::ImageView imageView(const Mat& image, const char* name);
/// The images of an InputArrayOfArrays, checked to be non-empty and to share size and type.
std::vector<Mat> imageList(InputArrayOfArrays images, const char* name);

/// Core execution options following OpenCV's thread setting (cv::setNumThreads).
core::Exec exec();

}  // namespace detail
}  // namespace ptm
}  // namespace cv
