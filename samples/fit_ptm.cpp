// SPDX-License-Identifier: Apache-2.0
// Fits a PTM to photos taken under known lights and writes it, with the core and ptmkit::photo_io:
//   sample_fit_ptm LIGHTS.lp [PHOTO_DIR] OUT.ptm
// Without PHOTO_DIR the .lp names the photos; with it, the folder's photos (natural order) take the
// .lp's lights in order. The photos are decoded a band of rows at a time, so memory stays near the
// output PTM's size, and the error printed is that of the file as written, read back.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "ptm/error.hpp"
#include "ptm/fit.hpp"
#include "ptm/format.hpp"
#include "ptm/lights.hpp"
#include "ptm/photo_io.hpp"

namespace {

// Streams every photo band by band into `add(views, y0)`: each view holds rows [y0, y0 + rows).
template <typename Add>
void streamPhotos(const std::vector<std::string>& paths, int bandRows, Add&& add) {
    std::vector<std::unique_ptr<ptm::photo_io::ImageReader>> readers;
    for (const auto& p : paths) readers.push_back(ptm::photo_io::openImage(p));
    const auto& first = *readers[0];
    for (const auto& r : readers)
        if (r->width() != first.width() || r->height() != first.height() || r->channels() != first.channels() ||
            r->type() != first.type())
            throw ptm::Error("differs in size, channels or depth from " + first.path(), r->path());
    std::vector<std::vector<std::uint8_t>> band(readers.size());
    std::vector<ptm::ImageView> views(readers.size());
    for (int y = 0; y < first.height(); y += bandRows) {
        const int rows = std::min(bandRows, first.height() - y);
        for (std::size_t i = 0; i < readers.size(); ++i) {
            auto& r = *readers[i];
            band[i].resize(r.rowBytes() * std::size_t(bandRows));
            r.readRows(band[i].data(), rows);
            views[i] = ptm::ImageView::packed(band[i].data(), r.width(), rows, r.channels(), r.type());
        }
        add(views, y);
    }
}

}  // namespace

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

        const auto probe = ptm::photo_io::openImage(paths[0]);
        ptm::FitParams options;  // LRGB, 8-bit samples fitted as they are encoded
        ptm::Fitter fitter(probe->width(), probe->height(), lights, options);
        streamPhotos(paths, fitter.bandRows(),
                     [&](const std::vector<ptm::ImageView>& views, int y) { fitter.addAll(views, y); });
        ptm::writePtm(out, fitter.finish());

        // The file as a viewer reads it, relit at each light against its photo.
        const ptm::Ptm written = ptm::readPtm(out);
        ptm::FitEvaluator evaluator(written, lights, options, false, false);
        streamPhotos(paths, fitter.bandRows(), [&](const std::vector<ptm::ImageView>& views, int y) {
            for (std::size_t i = 0; i < views.size(); ++i) evaluator.add(int(i), views[i], y);
        });
        const ptm::FitReport report = evaluator.report();
        std::printf("%zu photos %dx%d -> %s\n", paths.size(), written.width(), written.height(), out.c_str());
        std::printf("file RMSE: %.3f levels (of 255)\n", report.rmse * 255);
    } catch (const ptm::Error& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
    return 0;
}
