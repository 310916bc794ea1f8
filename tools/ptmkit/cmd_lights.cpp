// ptmkit lights: light directions from photos of a chrome sphere -> .lp (+ a diagnostic picture).
#include <cstdio>
#include <filesystem>
#include <optional>

#include "cli.hpp"
#include "file_plan.hpp"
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
    FilePlan files;
    files.output(out, "-o", kLpOutput);
    if (diagnostic) files.output(*diagnostic, "--diagnostic", kImageOutput);
    ptm::SphereOptions opt;
    opt.focalLength = a.getDouble("focal", 0);
    if (opt.focalLength < 0) throw UsageError("--focal must be positive (pixels)");
    opt.minContrast = a.getDouble("min-contrast", opt.minContrast);
    if (!(opt.minContrast >= 0 && opt.minContrast <= 1)) throw UsageError("--min-contrast: a fraction in 0..1");

    // The sphere: --circle, else --mask or the folder's *mask* image, else searched for.
    std::optional<ptm::Circle> circle;
    std::string maskPath;
    if (auto c = a.get("circle")) {
        const auto v = parseNumberList(*c, "--circle");
        if (v.size() != 3 || v[2] <= 0) throw UsageError("--circle: expected x,y,r in pixels, got '" + *c + "'");
        circle = ptm::Circle{v[0], v[1], v[2]};
    } else {
        std::string mask = a.get("mask", "");
        if (mask.empty() && !a.has("region"))
            for (const auto& e : std::filesystem::directory_iterator(dir)) {
                const std::string name = e.path().filename().string();
                if (isPhotoFile(name) && name.find("mask") != std::string::npos) mask = e.path().string();
            }
        if (!mask.empty()) {
            files.input(mask, "mask");
            maskPath = mask;
        }
    }
    ptm::SphereSearch search;
    if (auto r = a.get("region")) {
        if (circle || !maskPath.empty()) throw UsageError("--region searches for the sphere: do not combine it with --circle or --mask");
        const auto v = parseNumberList(*r, "--region");
        if (v.size() != 4 || v[2] < 1 || v[3] < 1)
            throw UsageError("--region: expected x,y,width,height in pixels, got '" + *r + "'");
        search.region = {int(v[0]), int(v[1]), int(v[2]), int(v[3])};
    }

    const auto paths = listPhotos(dir);
    if (paths.empty()) throw ptm::Error("no photos found", dir);
    for (const auto& p : paths) files.input(p, "photo");
    files.check();
    std::vector<Image> photos;
    std::vector<ptm::ImageView> views;
    for (const auto& p : paths) {
        photos.push_back(loadImage(p));
        views.push_back(photos.back().view());
        if (views.back().width != views[0].width || views.back().height != views[0].height)
            throw ptm::Error("size differs from " + paths[0], p);
    }
    if (!maskPath.empty()) {
        const Image mask = loadImage(maskPath);
        // One clear error instead of a "no highlight" line per photo.
        if (mask.width != views[0].width || mask.height != views[0].height)
            throw ptm::Error("the mask is " + std::to_string(mask.width) + "x" + std::to_string(mask.height) +
                                 " but the photos are " + std::to_string(views[0].width) + "x" +
                                 std::to_string(views[0].height),
                             maskPath);
        circle = ptm::circleFromMask(mask.view());
    }
    if (!circle) {
        try {
            circle = ptm::findSphere(views, search);
        } catch (const ptm::Error& e) {
            throw ptm::Error(e.reason(), dir, "sphere");
        }
        if (!a.quiet())
            std::fprintf(stderr, "lights: no mask: sphere found at (%.1f, %.1f), r %.1f (check the --diagnostic picture)\n",
                         circle->x, circle->y, circle->r);
    }
    std::vector<ptm::Highlight> highlights;
    std::vector<ptm::LightEntry> entries;
    const std::filesystem::path lpDir = std::filesystem::absolute(out).parent_path();
    for (std::size_t i = 0; i < paths.size(); ++i) {
        const std::string& p = paths[i];
        highlights.push_back(ptm::findHighlight(views[i], *circle, opt));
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
        const ptm::Image8 d = ptm::sphereDiagnostic(views, *circle, highlights);
        writeImage8(*diagnostic, d.width, d.height, 3, d.pixels.data());
    }
    if (entries.size() < 6)
        throw ptm::Error("only " + std::to_string(entries.size()) + " of " + std::to_string(paths.size()) +
                             " photos have a usable highlight; a PTM needs 6",
                         dir);
    ptm::writeLp(out, entries);
    if (!a.quiet())
        std::fprintf(stderr, "lights: %zu lights (circle %.1f, %.1f, r %.1f) -> %s\n", entries.size(), circle->x, circle->y,
                     circle->r, out.c_str());
    return entries.size() == paths.size() ? 0 : 1;
}

Command makeLightsCommand() {
    Command c;
    c.name = "lights";
    c.summary = "light directions from photos of a chrome sphere (.lp)";
    c.usage =
        "ptmkit lights --sphere DIR [--mask m.png | --circle x,y,r | --region x,y,w,h] -o lights.lp\n"
        "              [--diagnostic d.png]\n\n"
        "The photos of DIR (natural order, *mask* files left out) show a mirror sphere under each light.\n"
        "The sphere is given by a mask image (default: the folder's *mask* image) or its circle in pixels;\n"
        "without either (or with --region) it is searched for: the circle whose rim shows best in the\n"
        "photos (check it on the --diagnostic picture).\n"
        "Each photo's highlight is located (adaptive threshold, brightest blob) and reflected (viewer +z;\n"
        "--focal for a perspective camera). Photos without a clear highlight are reported and left out\n"
        "(exit code 1 then, the .lp is still written when 6 or more remain).";
    c.options = {
        {"sphere", true, "folder of sphere photos", "DIR"},
        {"mask", true, "mask image of the sphere", "FILE"},
        {"circle", true, "the sphere's circle in pixels (x right, y down)", "X,Y,R"},
        {"region", true, "search for the sphere inside this rectangle (pixels)", "X,Y,W,H"},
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
