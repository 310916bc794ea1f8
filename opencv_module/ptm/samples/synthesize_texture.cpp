// SPDX-License-Identifier: Apache-2.0
// Synthesizes a larger (optionally tileable) PTM from an example .ptm.
//
//   example_ptm_synthesize_texture <example.ptm> <out.ptm> [--size=256] [--block=32] [--seed=0]
//                                  [--tileable] [--crop=x,y,w,h] [--preview=tiles.png] [--map=map.yml]
//
// --preview writes the result relit from the upper left, 2×2 tiled (with --tileable the copies
// join without a visible seam); --map saves the source-coordinate map (cv::FileStorage).

#include <iostream>
#include <sstream>
#include <string>

#include "opencv2/core.hpp"
#include "opencv2/core/utility.hpp"
#include "opencv2/imgcodecs.hpp"
#include "opencv2/ptm.hpp"

int main(int argc, char** argv) {
    const cv::String keys =
        "{help h usage ? |      | print this message }"
        "{@example       |<none>| example .ptm file }"
        "{@output        |<none>| output .ptm file }"
        "{size           |256   | output width and height }"
        "{block          |32    | block size }"
        "{seed           |0     | random seed }"
        "{tileable       |false | make the output tile without seams }"
        "{crop           |      | use the region x,y,w,h of the example }"
        "{preview        |      | PNG of the result relit, 2x2 tiled }"
        "{map            |      | cv::FileStorage file for the source-coordinate map }";
    cv::CommandLineParser parser(argc, argv, keys);
    parser.about("Synthesizes a Polynomial Texture Map from an example by block quilting.");
    if (parser.has("help")) {
        parser.printMessage();
        return 0;
    }
    const std::string input = parser.get<std::string>("@example"), output = parser.get<std::string>("@output");
    const std::string crop = parser.get<std::string>("crop"), preview = parser.get<std::string>("preview");
    const std::string mapFile = parser.get<std::string>("map");
    const int size = parser.get<int>("size");
    cv::ptm::SynthesisParams params;
    params.blockSize = parser.get<int>("block");
    params.seed = parser.get<int>("seed");
    params.tileable = parser.get<bool>("tileable");
    if (!parser.check()) {
        parser.printErrors();
        return 2;
    }
    try {
        cv::Mat example = cv::ptm::readPTM(input);
        if (!crop.empty()) {
            std::istringstream in(crop);
            cv::Rect r;
            char c[3] = {};
            if (!(in >> r.x >> c[0] >> r.y >> c[1] >> r.width >> c[2] >> r.height) ||
                (r & cv::Rect(0, 0, example.cols, example.rows)) != r) {
                std::cerr << "--crop must be x,y,w,h inside the " << example.cols << "x" << example.rows
                          << " example\n";
                return 2;
            }
            example = example(r);  // an ROI: no copy
        }
        cv::Mat result, map;
        cv::TickMeter timer;
        timer.start();
        cv::ptm::synthesizePTM(example, cv::Size(size, size), result, params, mapFile.empty() ? cv::noArray() : map);
        timer.stop();
        cv::ptm::writePTM(output, result);
        if (!mapFile.empty()) {
            cv::FileStorage fs(mapFile, cv::FileStorage::WRITE);
            fs << "map" << map;
        }
        if (!preview.empty()) {
            cv::Mat img, tiled;
            cv::ptm::relight(result, cv::Vec3f(-0.5f, 0.5f, 0.707f), img);
            cv::repeat(img, 2, 2, tiled);
            if (!cv::imwrite(preview, tiled)) throw std::runtime_error("cannot write " + preview);
        }
        std::cout << "synthesized " << size << "x" << size << " from " << example.cols << "x" << example.rows << " in "
                  << timer.getTimeMilli() << " ms -> " << output << "\n";
        return 0;
    } catch (const std::exception& e) {
        std::cerr << "error: " << e.what() << "\n";
        return 1;
    }
}
