// SPDX-License-Identifier: Apache-2.0
// readPTM / writePTM: the core's .ptm reader and writer over coefficient Mats.

#include "precomp.hpp"

#include "ptm/format.hpp"

namespace cv {
namespace ptm {

Mat readPTM(const String& path) {
    Mat coeffs;
    const core::Ptm ptm = detail::callCore(CV_PTM_HERE, [&] { return core::readPtm(path); });
    detail::toMat(ptm, coeffs);
    return coeffs;
}

void writePTM(const String& path, InputArray coeffs, int fileFormat, int jpegQuality) {
    const Mat m = coeffs.getMat();
    const core::PtmFormat kind = detail::coeffFormat(m, "coeffs");
    core::WriteParams options;
    switch (fileFormat) {
        case PTM_FILE_AUTO:
            break;
        case PTM_FILE_LRGB:
            options.format = core::FileFormat::Lrgb;
            break;
        case PTM_FILE_RGB:
            options.format = core::FileFormat::Rgb;
            break;
        case PTM_FILE_JPEG_LRGB:
            options.format = core::FileFormat::JpegLrgb;
            break;
        default:
            CV_Error(Error::StsOutOfRange, "writePTM: unknown fileFormat " + std::to_string(fileFormat));
    }
    const bool lrgbFile = fileFormat == PTM_FILE_LRGB || fileFormat == PTM_FILE_JPEG_LRGB;
    if ((lrgbFile && kind != core::PtmFormat::Lrgb) || (fileFormat == PTM_FILE_RGB && kind != core::PtmFormat::Rgb))
        CV_Error(Error::StsBadArg,
                 "writePTM: " +
                     std::string(lrgbFile ? "LRGB file formats need CV_32FC(9)" : "PTM_FILE_RGB needs CV_32FC(18)") +
                     " coefficients, got " + typeToString(m.type()));
    CV_CheckGE(jpegQuality, 1, "writePTM: jpegQuality must be in 1..100");
    CV_CheckLE(jpegQuality, 100, "writePTM: jpegQuality must be in 1..100");
    options.jpegQuality = jpegQuality;
    detail::callCore(CV_PTM_HERE, [&] { core::writePtm(path, core::toPtm(detail::coeffView(m, "coeffs")), options); });
}

}  // namespace ptm
}  // namespace cv
