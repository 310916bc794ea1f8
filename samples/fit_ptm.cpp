// SPDX-License-Identifier: Apache-2.0
// Fits a PTM to photos taken under known lights and writes it, with the core and ptmkit::photo_io:
//   sample_fit_ptm LIGHTS.lp [PHOTO_DIR] OUT.ptm
// Without PHOTO_DIR the .lp names the photos; with it, the folder's photos (natural order) take the
// .lp's lights in order. The photos are decoded a band of rows at a time, so memory stays near the
// output PTM's size, and the error printed is that of the file as written, read back.
#include <cstdio>
#include <span>
#include <string>
#include <vector>

#include "ptm/error.hpp"
#include "ptm/fit.hpp"
#include "ptm/format.hpp"
#include "ptm/lights.hpp"
#include "ptm/photo_io.hpp"

int main(int argc, char** argv) {
    if (argc != 3 && argc != 4) {
        std::fprintf(stderr, "usage: %s LIGHTS.lp [PHOTO_DIR] OUT.ptm\n", argv[0]);
        return 2;
    }
    const std::string lp = argv[1], out = argv[argc - 1];
    try {
        const auto entries = ptm::readLp(lp, argc == 3);
        std::vector<ptm::Vec3> lights;
        std::vector<std::string> paths;
        for (const auto& e : entries) lights.push_back(e.direction), paths.push_back(e.path);
        if (argc == 4) paths = ptm::photo_io::listPhotos(argv[2]);
        if (paths.size() != lights.size())
            throw ptm::Error(std::to_string(paths.size()) + " photos for " + std::to_string(lights.size()) + " lights",
                             lp);

        ptm::photo_io::PhotoStack photos(paths);
        ptm::FitParams options;  // LRGB, 8-bit samples fitted as they are encoded
        ptm::Fitter fitter(photos.width(), photos.height(), lights, options);
        ptm::Exec exec;  // all hardware threads decode; the fit consumes one band at a time
        ptm::photo_io::streamPhotos(
            photos, exec, [&](std::span<const ptm::ImageView> views, int y) { fitter.addAll(views, y); },
            fitter.bandRows());
        ptm::writePtm(out, fitter.finish());

        // The file as a viewer reads it, relit at each light against its photo.
        const ptm::Ptm written = ptm::readPtm(out);
        ptm::FitEvaluator evaluator(written, lights, options, false, false);
        ptm::photo_io::PhotoStack again(paths);  // a second pass reads the photos again
        ptm::photo_io::streamPhotos(
            again, exec,
            [&](std::span<const ptm::ImageView> views, int y) {
                for (std::size_t i = 0; i < views.size(); ++i) evaluator.add(int(i), views[i], y);
            },
            fitter.bandRows());
        const ptm::FitReport report = evaluator.report();
        std::printf("%zu photos %dx%d -> %s\n", paths.size(), written.width(), written.height(), out.c_str());
        std::printf("file RMSE: %.3f levels (of 255)\n", report.rmse * 255);
    } catch (const ptm::Error& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
    return 0;
}
