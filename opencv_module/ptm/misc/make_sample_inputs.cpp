// SPDX-License-Identifier: Apache-2.0
// Generates small inputs for the samples' CTest runs (no real data needed):
//   <out>/obj.<i>.png   a synthetic PTM relit under 12 lights (a capture folder)
//   <out>/lights.lp     those lights (.lp: N, then "file x y z" lines)
//   <out>/sphere/       a rendered chrome sphere under the same lights + its mask
// Usage: ptm_make_sample_inputs <out folder>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "opencv2/core.hpp"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/ptm.hpp"
#include "synthetic_ptm.hpp"

int main(int argc, char** argv) {
    if (argc != 2) {
        std::fprintf(stderr, "usage: %s <out folder>\n", argv[0]);
        return 2;
    }
    try {
        const std::filesystem::path out = argv[1];
        std::filesystem::remove_all(out);
        std::filesystem::create_directories(out / "sphere");
        const cv::Mat coeffs = cv::ptm::synthetic::syntheticCoeffs(cv::Size(96, 80), 9, 7);
        const cv::Mat lights = cv::ptm::synthetic::testLights();
        std::vector<std::string> names;
        const cv::Size sphereSize(120, 120);
        const cv::Point2f centre(60, 60);
        for (int i = 0; i < lights.rows; ++i) {
            const cv::Vec3f l(lights.ptr<float>(i));
            cv::Mat img;
            cv::ptm::relight(coeffs, l, img);
            names.push_back("obj." + std::to_string(i) + ".png");
            if (!cv::imwrite((out / names.back()).string(), img) ||
                !cv::imwrite((out / "sphere" / ("chrome." + std::to_string(i) + ".png")).string(),
                             cv::ptm::synthetic::chromeSphere(sphereSize, centre, 50, l)))
                throw std::runtime_error("cannot write images into " + out.string());
        }
        cv::imwrite((out / "sphere" / "chrome.mask.png").string(),
                    cv::ptm::synthetic::chromeSphereMask(sphereSize, centre, 50));
        // The .lp file: N, then "name x y z" per photo.
        std::ofstream lp(out / "lights.lp");
        lp << lights.rows << "\n";
        for (int i = 0; i < lights.rows; ++i)
            lp << names[std::size_t(i)] << " " << lights.at<float>(i, 0) << " " << lights.at<float>(i, 1) << " "
               << lights.at<float>(i, 2) << "\n";
        if (!lp) throw std::runtime_error("cannot write " + (out / "lights.lp").string());
        std::printf("wrote %d captures, lights.lp and a chrome sphere into %s\n", lights.rows, out.string().c_str());
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
}
