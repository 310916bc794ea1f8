// ptmkit lights: light directions from photos of a chrome sphere -> .lp (+ a diagnostic picture).
#include <cstdio>
#include <filesystem>

#include "cli.hpp"
#include "image_load.hpp"
#include "image_save.hpp"
#include "inputs.hpp"
#include "ptm/error.hpp"
#include "ptm/lights.hpp"

namespace ptmkit {
namespace {

int runLights(const Args& a) {
    const std::string dir = a.require("sphere");
    const std::string out = a.require("output");
    const auto diagnostic = a.get("diagnostic");
    checkOutputFolder(out);
    if (diagnostic) {
        imageTypeFor(*diagnostic);
        checkOutputFolder(*diagnostic);
    }
    ptm::SphereOptions opt;
    opt.focalLength = a.getDouble("focal", 0);
    if (opt.focalLength < 0) throw UsageError("--focal must be positive (pixels)");
    opt.minContrast = a.getDouble("min-contrast", opt.minContrast);

    ptm::Circle circle;
    if (auto c = a.get("circle")) {
        const auto v = parseNumberList(*c, "--circle");
        if (v.size() != 3 || v[2] <= 0) throw UsageError("--circle: expected x,y,r in pixels, got '" + *c + "'");
        circle = {v[0], v[1], v[2]};
    } else {
        std::string mask = a.get("mask", "");
        if (mask.empty()) {  // the folder's own *mask* image
            for (const auto& e : std::filesystem::directory_iterator(dir)) {
                const std::string name = e.path().filename().string();
                if (isPhotoFile(name) && name.find("mask") != std::string::npos) mask = e.path().string();
            }
            if (mask.empty()) throw UsageError("lights: no --mask or --circle given and " + dir + " holds no *mask* image");
        }
        const Image m = loadImage(mask);
        circle = ptm::circleFromMask(m.view());
    }

    const auto paths = listPhotos(dir);
    if (paths.empty()) throw ptm::Error("no photos found", dir);
    std::vector<Image> photos;
    std::vector<ptm::ImageView> views;
    std::vector<ptm::Highlight> highlights;
    std::vector<ptm::LightEntry> entries;
    const std::filesystem::path lpDir = std::filesystem::absolute(out).parent_path();
    for (const auto& p : paths) {
        photos.push_back(loadImage(p));
        views.push_back(photos.back().view());
        if (views.back().width != views[0].width || views.back().height != views[0].height)
            throw ptm::Error("size differs from " + paths[0], p);
        highlights.push_back(ptm::findHighlight(views.back(), circle, opt));
        const auto& h = highlights.back();
        const std::string name = std::filesystem::path(p).filename().string();
        if (!h.found) {
            std::fprintf(stderr, "lights: %s rejected: %s\n", name.c_str(), h.reason.c_str());
            continue;
        }
        entries.push_back({std::filesystem::relative(std::filesystem::absolute(p), lpDir).string(), p, h.light});
        if (!a.quiet())
            std::fprintf(stderr, "lights: %-24s highlight (%.1f, %.1f) -> (%.4f, %.4f, %.4f)\n", name.c_str(), h.x, h.y,
                         double(h.light.x), double(h.light.y), double(h.light.z));
    }
    if (diagnostic) {
        const ptm::RgbImage d = ptm::sphereDiagnostic(views, circle, highlights);
        writeImage8(*diagnostic, d.width, d.height, 3, d.pixels.data());
    }
    if (entries.size() < 6)
        throw ptm::Error("only " + std::to_string(entries.size()) + " of " + std::to_string(paths.size()) +
                             " photos have a usable highlight; a PTM needs 6",
                         dir);
    ptm::writeLp(out, entries);
    if (!a.quiet())
        std::fprintf(stderr, "lights: %zu lights (circle %.1f, %.1f, r %.1f) -> %s\n", entries.size(), circle.x, circle.y,
                     circle.r, out.c_str());
    return entries.size() == paths.size() ? 0 : 1;
}

Command makeLightsCommand() {
    Command c;
    c.name = "lights";
    c.summary = "light directions from photos of a chrome sphere (.lp)";
    c.usage =
        "ptmkit lights --sphere DIR [--mask m.png | --circle x,y,r] -o lights.lp [--diagnostic d.png]\n\n"
        "The photos of DIR (natural order, *mask* files left out) show a mirror sphere under each light.\n"
        "The sphere is given by a mask image (default: the folder's *mask* image) or its circle in pixels.\n"
        "Each photo's highlight is located (adaptive threshold, brightest blob) and reflected (viewer +z;\n"
        "--focal for a perspective camera). Photos without a clear highlight are reported and left out\n"
        "(exit code 1 then, the .lp is still written when 6 or more remain).";
    c.options = {
        {"sphere", true, "folder of sphere photos", "DIR"},
        {"mask", true, "mask image of the sphere", "FILE"},
        {"circle", true, "the sphere's circle in pixels (x right, y down)", "X,Y,R"},
        {"output", true, "output .lp", "FILE", 'o'},
        {"diagnostic", true, "picture of the circle and the highlights found", "FILE"},
        {"focal", true, "focal length in pixels for the perspective model (default: orthographic)", "F"},
        {"min-contrast", true, "smallest highlight peak above the sphere's median, 0..1 (default 0.2)", "C"},
    };
    c.run = runLights;
    return c;
}

}  // namespace

PTMKIT_COMMAND(makeLightsCommand)

}  // namespace ptmkit
