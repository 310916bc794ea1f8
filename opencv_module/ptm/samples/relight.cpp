// SPDX-License-Identifier: Apache-2.0
// Relights a .ptm file to PNG images: a ring of lights, or the lights given.
//
//   example_ptm_relight <in.ptm> <out folder> [--count=8] [--elevation=45] [--mode=default]
//                       [--light=x,y,z] [--normals]
//
// Writes <out>/relit_<i>.png (8-bit BGR) for each light, and <out>/normals.png (the normal map
// as colours) with --normals.

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "opencv2/core.hpp"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/ptm.hpp"

int main(int argc, char** argv) {
    const cv::String keys =
        "{help h usage ? |        | print this message }"
        "{@input         |<none>  | input .ptm file }"
        "{@output        |<none>  | output folder (created) }"
        "{count          |8       | number of lights on the ring }"
        "{elevation      |45      | elevation of the ring, degrees above the image plane }"
        "{light          |        | one light x,y,z instead of the ring }"
        "{mode           |default | default, gain, specular or normals }"
        "{gain           |2       | diffuse gain (mode gain) }"
        "{normals        |false   | also write normals.png }";
    cv::CommandLineParser parser(argc, argv, keys);
    parser.about("Relights a Polynomial Texture Map to PNG images.");
    if (parser.has("help")) {
        parser.printMessage();
        return 0;
    }
    const std::string input = parser.get<std::string>("@input"), output = parser.get<std::string>("@output");
    const std::string modeName = parser.get<std::string>("mode"), lightArg = parser.get<std::string>("light");
    const int count = parser.get<int>("count");
    const double elevation = parser.get<double>("elevation");
    cv::ptm::RelightParams params;
    params.gain = parser.get<float>("gain");
    const bool normals = parser.get<bool>("normals");
    if (!parser.check()) {
        parser.printErrors();
        return 2;
    }
    const int mode = modeName == "default"    ? cv::ptm::RELIGHT_DEFAULT
                     : modeName == "gain"     ? cv::ptm::RELIGHT_DIFFUSE_GAIN
                     : modeName == "specular" ? cv::ptm::RELIGHT_SPECULAR
                     : modeName == "normals"  ? cv::ptm::RELIGHT_NORMALS
                                              : -1;
    if (mode < 0 || count < 1) {
        std::cerr << "unknown --mode " << modeName << " or --count < 1\n";
        return 2;
    }
    std::vector<cv::Vec3f> lights;
    if (!lightArg.empty()) {
        std::istringstream in(lightArg);
        cv::Vec3f l;
        char c1 = 0, c2 = 0;
        if (!(in >> l[0] >> c1 >> l[1] >> c2 >> l[2]) || c1 != ',' || c2 != ',') {
            std::cerr << "--light must be x,y,z\n";
            return 2;
        }
        lights.push_back(l);
    } else {
        const double e = elevation * CV_PI / 180;
        for (int i = 0; i < count; ++i) {
            const double a = 2 * CV_PI * i / count;
            lights.emplace_back(float(std::cos(e) * std::cos(a)), float(std::cos(e) * std::sin(a)), float(std::sin(e)));
        }
    }
    try {
        const cv::Mat coeffs = cv::ptm::readPTM(input);
        std::filesystem::create_directories(output);
        // A sweep relights the same coefficients many times: prepare them once.
        const cv::Ptr<cv::ptm::Relighter> relighter = cv::ptm::createRelighter(coeffs);
        cv::Mat img;
        for (std::size_t i = 0; i < lights.size(); ++i) {
            relighter->relight(lights[i], img, mode, CV_8U, params);
            char name[32];
            std::snprintf(name, sizeof name, "relit_%03zu.png", i);
            if (!cv::imwrite(output + "/" + name, img)) throw std::runtime_error("cannot write " + output + "/" + name);
        }
        if (normals) {
            cv::Mat n, colours;
            cv::ptm::computeNormals(coeffs, n);
            // (x, y, z) in [-1, 1] to an 8-bit BGR image with R = x, G = y, B = z (the usual look).
            cv::Mat channels[3];
            cv::split(n, channels);
            std::swap(channels[0], channels[2]);
            cv::merge(channels, 3, colours);
            colours.convertTo(colours, CV_8U, 127.5, 127.5);
            cv::imwrite(output + "/normals.png", colours);
        }
        std::cout << "wrote " << lights.size() << " relit " << coeffs.cols << "x" << coeffs.rows << " images to "
                  << output << "\n";
        return 0;
    } catch (const std::exception& e) {
        std::cerr << "error: " << e.what() << "\n";
        return 1;
    }
}
