// SPDX-License-Identifier: Apache-2.0
// fitPTM / estimateLightsFromSphere: the core's fitter over BGR Mats (no conversion of the
// images: the core reads 8U/16U/32F BGR rows with any stride).

#include "precomp.hpp"

#include <cmath>
#include <string>

namespace cv {
namespace ptm {

void fitPTM(InputArrayOfArrays images, InputArray lightDirs, OutputArray coeffs, int format, const FitParams& params) {
    CV_Check(format, format == PTM_LRGB || format == PTM_RGB, "fitPTM: format must be PTM_LRGB or PTM_RGB");
    const std::vector<Mat> list = detail::imageList(images, "fitPTM: images");
    CV_CheckGE(int(list.size()), 6, "fitPTM needs at least 6 images (one biquadratic has 6 coefficients)");
    const std::vector<core::Vec3> lights = detail::lightsFromMat(lightDirs, "fitPTM: lightDirs");
    if (lights.size() != list.size())
        CV_Error(Error::StsUnmatchedSizes,
                 "fitPTM: " + std::to_string(list.size()) + " images but " + std::to_string(lights.size()) + " lights");
    std::vector<core::ImageView> views;
    views.reserve(list.size());
    for (const Mat& m : list) views.push_back(detail::imageView(m, "fitPTM: images"));
    core::FitParams options;
    options.kind = format == PTM_LRGB ? core::PtmFormat::Lrgb : core::PtmFormat::Rgb;
    options.exec = detail::exec();
    // Near lights: the rows are positions; the core's checks (checkNearLights) name the light.
    CV_Check(params.imageWidth, params.imageWidth >= 0 && std::isfinite(params.imageWidth),
             "fitPTM: params.imageWidth must be >= 0 (0: distant lights) and finite");
    std::vector<core::Vec3> directions = lights;
    if (params.imageWidth > 0) {
        const core::NearLights near{lights, params.imageWidth, params.planeHeight};
        // Checked first, so a lamp below the plane is reported as such; the fitter then takes
        // the directions from the image centre (only their count matters with near lights).
        detail::callCore(CV_PTM_HERE,
                         [&] { core::checkNearLights(near, lights.size(), views[0].width, views[0].height); });
        directions = core::nearLightDirections(near);
        options.nearLights = near;
    }
    const core::Ptm ptm = detail::callCore(CV_PTM_HERE, [&] { return core::fitPtm(views, directions, options); });
    detail::toMat(ptm, coeffs);
}

}  // namespace ptm
}  // namespace cv
