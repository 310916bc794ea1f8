// SPDX-License-Identifier: Apache-2.0
// Mat <-> core conversions shared by every function of the module.

#include "precomp.hpp"

#include <algorithm>
#include <string>

namespace cv {
namespace ptm {
namespace detail {

core::PtmFormat coeffFormat(const Mat& coeffs, const char* name) {
    if (coeffs.empty()) CV_Error(Error::StsBadArg, std::string(name) + " is empty");
    CV_CheckEQ(coeffs.dims, 2, "PTM coefficients must be a 2-D Mat");
    CV_CheckDepthEQ(coeffs.depth(), CV_32F, "PTM coefficients must be CV_32FC(9) (LRGB) or CV_32FC(18) (RGB)");
    CV_Check(coeffs.channels(), coeffs.channels() == 9 || coeffs.channels() == 18,
             "PTM coefficients must have 9 (LRGB: a0..a5, B, G, R) or 18 (RGB: a0..a5 of B, G, R) channels");
    return coeffs.channels() == 9 ? core::PtmFormat::Lrgb : core::PtmFormat::Rgb;
}

int planeOfChannel(core::PtmFormat kind, int c) {
    if (kind == core::PtmFormat::Lrgb) return c < 6 ? c : 14 - c;  // B,G,R (6,7,8) <-> R,G,B
    return 6 * (2 - c / 6) + c % 6;                                // blocks B,G,R <-> R,G,B
}

core::CoeffView coeffView(const Mat& coeffs, const char* name) {
    const core::PtmFormat kind = coeffFormat(coeffs, name);
    // Mats of CV_32F data always have float-aligned rows; a user-wrapped buffer might not.
    CV_Assert(coeffs.step[0] % sizeof(float) == 0);
    int order[18];
    for (int p = 0; p < core::planeCount(kind); ++p) order[p] = planeOfChannel(kind, p);
    return core::CoeffView::interleaved(coeffs.ptr<float>(), coeffs.cols, coeffs.rows, kind, coeffs.channels(),
                                        std::ptrdiff_t(coeffs.step[0] / sizeof(float)), order);
}

void toMat(const core::Ptm& ptm, OutputArray dst) {
    CV_Assert(!ptm.empty());
    std::vector<Mat> channels(std::size_t(ptm.planes()));
    for (int c = 0; c < ptm.planes(); ++c)  // headers over the core's planes (read only)
        channels[std::size_t(c)] =
            Mat(ptm.height(), ptm.width(), CV_32F, const_cast<float*>(ptm.plane(planeOfChannel(ptm.kind(), c))));
    merge(channels, dst);
}

std::vector<core::Vec3> lightsFromMat(InputArray lightDirs, const char* name) {
    Mat l = lightDirs.getMat();
    if (l.empty()) CV_Error(Error::StsBadArg, std::string(name) + " is empty");
    // CV_64F too: numpy's default float, which cv2 passes on as it is.
    if (l.depth() == CV_64F) l.convertTo(l, CV_32F);
    if (l.type() == CV_32FC3 && (l.cols == 1 || l.rows == 1)) l = l.reshape(1, int(l.total()));
    if (l.type() != CV_32FC1 || l.dims != 2 || l.cols != 3)
        CV_Error(Error::StsBadArg,
                 std::string(name) + " must be an N×3 CV_32F or CV_64F matrix (or N×1 3-channel), got " +
                     typeToString(l.type()) + " of " + std::to_string(l.rows) + "×" + std::to_string(l.cols));
    std::vector<core::Vec3> lights(std::size_t(l.rows));
    for (int i = 0; i < l.rows; ++i) {
        const float* r = l.ptr<float>(i);
        lights[std::size_t(i)] = {r[0], r[1], r[2]};
    }
    return lights;
}

core::ImageView imageView(const Mat& image, const char* name) {
    if (image.empty()) CV_Error(Error::StsBadArg, std::string(name) + " is empty");
    CV_CheckEQ(image.dims, 2, "images must be 2-D");
    CV_Check(image.channels(), image.channels() == 1 || image.channels() == 3, "images must have 1 or 3 channels");
    core::ImageView v;
    switch (image.depth()) {
        case CV_8U:
            v.type = core::SampleType::U8;
            break;
        case CV_16U:
            v.type = core::SampleType::U16;
            break;
        case CV_32F:
            v.type = core::SampleType::F32;
            break;
        default:
            CV_Error(Error::StsUnsupportedFormat,
                     std::string(name) + ": depth must be CV_8U, CV_16U or CV_32F, got " + typeToString(image.type()));
    }
    v.data = image.data;
    v.width = image.cols;
    v.height = image.rows;
    v.channels = image.channels();
    v.rowStride = std::ptrdiff_t(image.step[0]);
    v.order = core::ChannelOrder::Bgr;
    return v;
}

std::vector<Mat> imageList(InputArrayOfArrays images, const char* name) {
    // A single Mat would be taken row by row by getMatVector: only sequences are accepted.
    const _InputArray::KindFlag kind = images.kind();
    if (kind != _InputArray::STD_VECTOR_MAT && kind != _InputArray::STD_ARRAY_MAT &&
        kind != _InputArray::STD_VECTOR_UMAT)
        CV_Error(Error::StsBadArg, std::string(name) + " must be a sequence of images (std::vector<Mat>)");
    if (images.empty()) CV_Error(Error::StsBadArg, std::string(name) + " is empty");
    std::vector<Mat> list;
    images.getMatVector(list);
    for (std::size_t i = 0; i < list.size(); ++i) {
        if (list[i].empty()) CV_Error(Error::StsBadArg, std::string(name) + "[" + std::to_string(i) + "] is empty");
        if (list[i].size() != list[0].size())
            CV_Error(Error::StsUnmatchedSizes, std::string(name) + "[" + std::to_string(i) + "] is " +
                                                   std::to_string(list[i].cols) + "×" + std::to_string(list[i].rows) +
                                                   ", " + name + "[0] is " + std::to_string(list[0].cols) + "×" +
                                                   std::to_string(list[0].rows));
        if (list[i].type() != list[0].type())
            CV_Error(Error::StsUnmatchedFormats, std::string(name) + "[" + std::to_string(i) + "] is " +
                                                     typeToString(list[i].type()) + ", " + name + "[0] is " +
                                                     typeToString(list[0].type()));
    }
    return list;
}

core::Exec exec() {
    core::Exec e;
    e.threads = std::max(1, getNumThreads());
    return e;
}

}  // namespace detail
}  // namespace ptm
}  // namespace cv
