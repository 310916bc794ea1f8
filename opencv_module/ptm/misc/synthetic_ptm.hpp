// SPDX-License-Identifier: Apache-2.0
// Synthetic inputs shared by the module's tests and the generator of the samples' inputs
// (misc/make_sample_inputs.cpp): a smooth PTM with a colour pattern, a 12-light rig, and a
// rendered chrome sphere. Kept in the module, not in ptmkit_test_support (tests/support): the
// module also builds inside an OpenCV source tree without ptmkit's tests/, and its sample-input
// generator ships with it; these makers speak cv::Mat and cv::RNG, the library speaks ptm::Ptm.
#pragma once

#include <cmath>
#include <algorithm>
#include <cstdint>

#include "opencv2/core.hpp"

namespace cv {
namespace ptm {
namespace synthetic {

/// A smooth, non-trivial PTM (deterministic for a seed): LRGB (9 channels) or RGB (18).
/// Its polynomials are those of a bumpy surface under a Lambert-like response, so they relight
/// into [0, 1] for lights in the upper hemisphere.
inline cv::Mat syntheticCoeffs(cv::Size size, int channels, std::uint64_t seed = 1) {
    CV_Assert(channels == 9 || channels == 18);
    cv::RNG rng(seed);
    const float phase = float(rng.uniform(0.0, 6.28)), freq = float(rng.uniform(0.05, 0.15));
    cv::Mat m(size, CV_32FC(channels));
    for (int y = 0; y < size.height; ++y) {
        float* row = m.ptr<float>(y);
        for (int x = 0; x < size.width; ++x) {
            // Normal of a height field sin(fx + phase) * cos(fy): L ~ 0.6 n.l + quadratic falloff.
            const float nx = 0.5f * std::cos(freq * float(x) + phase) * std::cos(freq * float(y));
            const float ny = -0.5f * std::sin(freq * float(x) + phase) * std::sin(freq * float(y));
            const float a[6] = {-0.15f, -0.12f, 0.05f * nx, 0.6f * nx, 0.6f * ny, 0.55f};
            const float bgr[3] = {0.3f + 0.2f * std::sin(0.11f * float(x)), 0.5f + 0.1f * std::cos(0.07f * float(y)),
                                  0.6f + 0.2f * std::sin(0.05f * float(x + y))};
            float* px = row + std::size_t(x) * std::size_t(channels);
            if (channels == 9) {
                for (int i = 0; i < 6; ++i) px[i] = a[i];
                for (int c = 0; c < 3; ++c) px[6 + c] = bgr[c];
            } else {
                for (int c = 0; c < 3; ++c)
                    for (int i = 0; i < 6; ++i)
                        px[6 * c + i] = a[i] * bgr[c] * (1.0f + 0.1f * float(c) * float(i == 5));
            }
        }
    }
    return m;
}

/// A 12-light rig: N×3 CV_32F unit vectors, z > 0, well spread (two interleaved rings).
inline cv::Mat testLights() {
    cv::Mat l(12, 3, CV_32F);
    for (int i = 0; i < 12; ++i) {
        // Two rings (elevations 35° and 60°), azimuths interleaved so no three are collinear.
        const double elev = (i % 2 ? 60.0 : 35.0) * CV_PI / 180, azim = (30.0 * i + 7.0) * CV_PI / 180;
        l.at<float>(i, 0) = float(std::cos(elev) * std::cos(azim));
        l.at<float>(i, 1) = float(std::cos(elev) * std::sin(azim));
        l.at<float>(i, 2) = float(std::sin(elev));
    }
    return l;
}

/// A mirror sphere seen orthographically: the highlight of light l sits where the normal is the
/// half vector of l and the view (0, 0, 1); rendered as a small bright spot on a grey ball.
inline cv::Mat chromeSphere(cv::Size size, cv::Point2f centre, float radius, const cv::Vec3f& light) {
    cv::Vec3f h = light + cv::Vec3f(0, 0, 1);
    h /= float(cv::norm(h));
    const cv::Point2f spot(centre.x + radius * h[0], centre.y - radius * h[1]);  // image y points down
    cv::Mat img(size, CV_8UC3, cv::Scalar::all(0));
    for (int y = 0; y < size.height; ++y)
        for (int x = 0; x < size.width; ++x) {
            const float dx = float(x) - centre.x, dy = float(y) - centre.y;
            if (dx * dx + dy * dy > radius * radius) continue;
            const float d2 = (float(x) - spot.x) * (float(x) - spot.x) + (float(y) - spot.y) * (float(y) - spot.y);
            const int v = 40 + int(215.0f * std::exp(-d2 / 4.0f));
            img.at<cv::Vec3b>(y, x) = cv::Vec3b::all(uchar(std::min(v, 255)));
        }
    return img;
}

/// The mask of chromeSphere's ball: CV_8UC1, 255 inside.
inline cv::Mat chromeSphereMask(cv::Size size, cv::Point2f centre, float radius) {
    cv::Mat mask(size, CV_8UC1, cv::Scalar(0));
    for (int y = 0; y < size.height; ++y)
        for (int x = 0; x < size.width; ++x) {
            const float dx = float(x) - centre.x, dy = float(y) - centre.y;
            if (dx * dx + dy * dy <= radius * radius) mask.at<uchar>(y, x) = 255;
        }
    return mask;
}

}  // namespace synthetic
}  // namespace ptm
}  // namespace cv
