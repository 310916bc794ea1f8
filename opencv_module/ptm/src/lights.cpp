// SPDX-License-Identifier: Apache-2.0
// estimateLightsFromSphere / readLightPositions: the core's chrome-sphere estimator and .lp
// reader, with results as N×3 CV_32F Mats.

#include "precomp.hpp"

#include <string>

#include "ptm/lights.hpp"

namespace cv {
namespace ptm {

namespace {

void writeLights(const std::vector<core::Vec3>& lights, OutputArray lightDirs) {
    lightDirs.create(int(lights.size()), 3, CV_32F);
    Mat out = lightDirs.getMat();
    for (int i = 0; i < out.rows; ++i) {
        const core::Vec3& l = lights[std::size_t(i)];
        float* row = out.ptr<float>(i);
        row[0] = l.x, row[1] = l.y, row[2] = l.z;
    }
}

}  // namespace

void estimateLightsFromSphere(InputArrayOfArrays sphereImages, InputArray sphereMask, OutputArray lightDirs) {
    const std::vector<Mat> photos = detail::imageList(sphereImages, "estimateLightsFromSphere: sphereImages");
    const Mat mask = sphereMask.getMat();
    if (mask.empty()) CV_Error(Error::StsBadArg, "estimateLightsFromSphere: sphereMask is empty");
    CV_CheckTypeEQ(mask.type(), CV_8UC1, "estimateLightsFromSphere: sphereMask must be CV_8UC1");
    if (mask.size() != photos[0].size())
        CV_Error(Error::StsUnmatchedSizes, "estimateLightsFromSphere: sphereMask is " + std::to_string(mask.cols) +
                                               "×" + std::to_string(mask.rows) + ", the photos " +
                                               std::to_string(photos[0].cols) + "×" + std::to_string(photos[0].rows));
    const core::ImageView maskView = detail::imageView(mask, "estimateLightsFromSphere: sphereMask");
    const core::Circle circle = detail::callCore(CV_PTM_HERE, [&] { return core::circleFromMask(maskView); });
    std::vector<core::Vec3> lights;
    for (std::size_t i = 0; i < photos.size(); ++i) {
        const core::ImageView photo = detail::imageView(photos[i], "estimateLightsFromSphere: sphereImages");
        const core::Highlight h = detail::callCore(CV_PTM_HERE, [&] { return core::findHighlight(photo, circle); });
        if (!h.found)
            CV_Error(Error::StsError, "estimateLightsFromSphere: no usable highlight in sphereImages[" +
                                          std::to_string(i) + "]: " + h.reason);
        lights.push_back(h.light);
    }
    writeLights(lights, lightDirs);
}

void readLightPositions(const String& path, std::vector<String>& imageFiles, OutputArray lightDirs) {
    const std::vector<core::LightEntry> entries = detail::callCore(CV_PTM_HERE, [&] { return core::readLp(path); });
    std::vector<core::Vec3> lights;
    imageFiles.clear();
    for (const core::LightEntry& e : entries) {
        imageFiles.push_back(e.path);
        lights.push_back(e.direction);
    }
    writeLights(lights, lightDirs);
}

}  // namespace ptm
}  // namespace cv
