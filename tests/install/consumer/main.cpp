// SPDX-License-Identifier: Apache-2.0
// Consumer of an installed ptmkit: builds a PTM with the core, relights it, and (with the OpenCV
// module) round-trips it through cv::ptm. Exit code 0 = everything matched.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include <cstring>

#include "ptm/ptm.hpp"  // the umbrella header, which includes the generated ptm/version.hpp
#ifdef CONSUMER_WITH_OPENCV
#include "opencv2/ptm.hpp"
#endif
#ifdef CONSUMER_WITH_PHOTO_IO
#include <fstream>

#include "ptm/photo_io.hpp"
#endif

int main() {
    static_assert(PTMKIT_VERSION_NUMBER ==
                  PTMKIT_VERSION_MAJOR * 10000 + PTMKIT_VERSION_MINOR * 100 + PTMKIT_VERSION_PATCH);
    if (std::strcmp(ptm::kVersionString, PTMKIT_EXPECTED_VERSION) != 0) {
        std::fprintf(stderr, "installed ptm/version.hpp says %s, the package %s\n", ptm::kVersionString,
                     PTMKIT_EXPECTED_VERSION);
        return 1;
    }
    try {
        // A flat grey LRGB PTM lit from the front: L = 1 everywhere -> colour 0.5 -> byte 128.
        ptm::Ptm p(8, 4, ptm::PtmFormat::Lrgb);
        for (int y = 0; y < 4; ++y)
            for (int x = 0; x < 8; ++x) {
                p.at(5, x, y) = 1.0f;
                for (int c = 0; c < 3; ++c) p.at(ptm::lrgbColourPlane(c), x, y) = 0.5f;
            }
        const std::vector<std::uint8_t> rgb = ptm::relight8(p, {0, 0, 1}).pixels;
        if (rgb.size() != 8 * 4 * 3 || rgb[0] != 128) {
            std::fprintf(stderr, "core relight gave %d\n", rgb.empty() ? -1 : int(rgb[0]));
            return 1;
        }
        const std::filesystem::path file = std::filesystem::temp_directory_path() / "ptmkit_consumer.ptm";
        ptm::writePtm(file.string(), p);
#ifdef CONSUMER_WITH_OPENCV
        const cv::Mat coeffs = cv::ptm::readPTM(file.string());
        cv::Mat img;
        cv::ptm::relight(coeffs, cv::Vec3f(0, 0, 1), img);
        if (coeffs.type() != CV_32FC(9) || img.size() != cv::Size(8, 4) ||
            img.at<cv::Vec3b>(2, 3) != cv::Vec3b::all(128)) {
            std::fprintf(stderr, "cv::ptm round trip mismatch\n");
            return 1;
        }
        std::printf("ptmkit::core and ptmkit::opencv_ptm work from the install prefix\n");
#else
        std::printf("ptmkit::core works from the install prefix\n");
#endif
#ifdef CONSUMER_WITH_PHOTO_IO
        // ptmkit::photo_io: a 2x1 PGM decoded back.
        const std::filesystem::path pgm = std::filesystem::temp_directory_path() / "ptmkit_consumer.pgm";
        std::ofstream(pgm, std::ios::binary) << "P5\n2 1\n255\n" << char(7) << char(200);
        const ptm::photo_io::Image im = ptm::photo_io::loadImage(pgm.string());
        std::filesystem::remove(pgm);
        if (im.width != 2 || im.channels != 1 || im.bytes != std::vector<std::uint8_t>{7, 200}) {
            std::fprintf(stderr, "ptmkit::photo_io decoded a different PGM\n");
            return 1;
        }
        std::printf("ptmkit::photo_io works from the install prefix\n");
#endif
        std::filesystem::remove(file);
        return 0;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
}
