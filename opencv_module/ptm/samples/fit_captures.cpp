// SPDX-License-Identifier: Apache-2.0
// Fits a PTM to a capture folder and writes it as a .ptm file.
//
//   example_ptm_fit_captures <folder> <out.ptm> --lights=<file.lp>
//   example_ptm_fit_captures <folder> <out.ptm> --sphere=<chrome folder>
//
// With --lights, a .lp file lists the photos and their lights (x right, y up, z toward the
// camera); names are resolved against the .lp file's folder. With --sphere, the folder holds
// <name>.<i>.png photos and the chrome folder <name>.<i>.png photos of a mirror sphere under the
// same lights plus <name>.mask.png; the lights are estimated from the sphere.

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "opencv2/core.hpp"
#include "opencv2/core/utility.hpp"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/ptm.hpp"

namespace {

/// The photos <name>.<i>.png of a folder, in the order of i (the mask, if any, left out).
std::vector<std::string> numberedImages(const std::string& folder) {
    std::vector<cv::String> files;
    cv::glob(folder + "/*.png", files, false);
    std::vector<std::pair<int, std::string>> numbered;
    for (const cv::String& f : files) {
        const std::size_t dot = f.rfind('.'), prev = f.rfind('.', dot - 1);
        if (prev == std::string::npos) continue;
        const std::string index = f.substr(prev + 1, dot - prev - 1);
        if (index.empty() || index.find_first_not_of("0123456789") != std::string::npos) continue;
        numbered.emplace_back(std::stoi(index), f);
    }
    std::sort(numbered.begin(), numbered.end());
    std::vector<std::string> out;
    for (const auto& n : numbered) out.push_back(n.second);
    return out;
}

std::vector<cv::Mat> readAll(const std::vector<std::string>& files) {
    std::vector<cv::Mat> images;
    for (const std::string& f : files) {
        // 8- or 16-bit as stored, always 3 channels (BGR).
        images.push_back(cv::imread(f, cv::IMREAD_ANYDEPTH | cv::IMREAD_COLOR));
        if (images.back().empty()) throw std::runtime_error("cannot read image " + f);
    }
    return images;
}

}  // namespace

int main(int argc, char** argv) {
    const cv::String keys =
        "{help h usage ? |      | print this message }"
        "{@folder        |<none>| capture folder }"
        "{@output        |<none>| output .ptm file }"
        "{lights         |      | .lp file: N, then one line per photo: file x y z }"
        "{sphere         |      | folder of chrome-sphere photos (<name>.<i>.png + <name>.mask.png) }"
        "{rgb            |false | fit an RGB PTM (one polynomial per channel) instead of LRGB }"
        "{jpeg           |0     | write PTM_FORMAT_JPEG_LRGB with this quality (1..100); 0 = uncompressed }"
        "{threads        |-1    | threads (cv::setNumThreads); -1 = OpenCV's default }";
    cv::CommandLineParser parser(argc, argv, keys);
    parser.about("Fits a Polynomial Texture Map to photographs taken under known lights.");
    if (parser.has("help")) {
        parser.printMessage();
        return 0;
    }
    const std::string folder = parser.get<std::string>("@folder"), output = parser.get<std::string>("@output");
    const std::string lightsFile = parser.get<std::string>("lights"), sphere = parser.get<std::string>("sphere");
    const bool rgb = parser.get<bool>("rgb");
    const int jpeg = parser.get<int>("jpeg"), threads = parser.get<int>("threads");
    if (!parser.check() || lightsFile.empty() == sphere.empty()) {
        parser.printErrors();
        std::cerr << "give exactly one of --lights and --sphere\n";
        return 2;
    }
    if (threads >= 0) cv::setNumThreads(threads);
    try {
        std::vector<std::string> files;
        cv::Mat lights;
        if (!lightsFile.empty()) {
            std::vector<cv::String> listed;
            cv::ptm::readLightPositions(lightsFile, listed, lights);
            files.assign(listed.begin(), listed.end());
        } else {
            const std::vector<std::string> chrome = numberedImages(sphere);
            std::vector<cv::String> masks;
            cv::glob(sphere + "/*.mask.png", masks, false);
            if (masks.size() != 1) throw std::runtime_error("expected one *.mask.png in " + sphere);
            const cv::Mat mask = cv::imread(masks[0], cv::IMREAD_GRAYSCALE);
            cv::ptm::estimateLightsFromSphere(readAll(chrome), mask, lights);
            files = numberedImages(folder);
            std::cout << "lights estimated from " << chrome.size() << " sphere photos:\n" << lights << "\n";
        }
        const std::vector<cv::Mat> images = readAll(files);
        cv::Mat coeffs;
        cv::TickMeter timer;
        timer.start();
        cv::ptm::fitPTM(images, lights, coeffs, rgb ? cv::ptm::PTM_RGB : cv::ptm::PTM_LRGB);
        timer.stop();
        cv::ptm::writePTM(output, coeffs, jpeg > 0 ? cv::ptm::PTM_FILE_JPEG_LRGB : cv::ptm::PTM_FILE_AUTO,
                          jpeg > 0 ? jpeg : 95);
        std::cout << "fitted " << images.size() << " images of " << coeffs.cols << "x" << coeffs.rows << " in "
                  << timer.getTimeMilli() << " ms -> " << output << "\n";
        return 0;
    } catch (const std::exception& e) {  // cv::Exception included
        std::cerr << "error: " << e.what() << "\n";
        return 1;
    }
}
