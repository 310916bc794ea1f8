// SPDX-License-Identifier: Apache-2.0
// ptmkit lights: light directions from photos of a chrome sphere -> .lp (+ a diagnostic picture).
#include <cstdio>
#include <filesystem>
#include <map>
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

const OutputKind kLightsOutput{{"lp", "dome"}};

// One --sphere and what follows it (--mask, --circle) up to the next --sphere.
struct SphereSpec {
    std::string dir, mask;
    std::optional<ptm::Circle> circle;
};

std::vector<SphereSpec> sphereSpecs(const Args& a) {
    std::vector<SphereSpec> specs;
    // With one sphere the options may come in any order (as before several were possible).
    const bool one = a.getAll("sphere").size() == 1;
    if (one) specs.push_back({*a.get("sphere"), {}, {}});
    for (const auto& [name, value] : a.inOrder()) {
        if (name == "sphere") {
            if (!one) specs.push_back({value, {}, {}});
        } else if (name == "mask" || name == "circle") {
            if (specs.empty())
                throw UsageError("--" + name + " applies to the --sphere before it: give --sphere first");
            if (specs.back().circle || !specs.back().mask.empty())
                throw UsageError("--sphere " + specs.back().dir + ": give one --mask or --circle");
            if (name == "mask") {
                specs.back().mask = value;
            } else {
                const auto v = parseNumberList(value, "--circle");
                if (v.size() != 3 || v[2] <= 0)
                    throw UsageError("--circle: expected x,y,r in pixels, got '" + value + "'");
                specs.back().circle = ptm::Circle{v[0], v[1], v[2]};
            }
        }
    }
    if (specs.empty()) throw UsageError("missing --sphere");
    return specs;
}

// Two or more spheres (or a .dome output): per light the point where the rays of its highlights
// on every sphere meet, written as a lights3d .dome; every light must be found (else nothing is
// written). With one sphere, a directional .dome.
int runSpheres(const Args& a, const std::vector<SphereSpec>& specs) {
    const std::string out = a.require("output");
    if (fileExtension(out) != "dome")
        throw UsageError("positions from several spheres are written to a .dome (-o lights.dome)");
    if (a.has("focal")) throw UsageError("--focal: positions from several spheres use the orthographic model");
    if (a.has("region")) throw UsageError("--region: with several spheres give each a --mask or a --circle");
    const auto diagnostic = a.get("diagnostic"), lpOut = a.get("lp");
    const double imageWidth = a.getDouble("image-width", 1.0);
    if (!(imageWidth > 0)) throw UsageError("--image-width must be positive");
    const double maxMiss = a.getDouble("max-miss", 0.02);
    if (!(maxMiss > 0)) throw UsageError("--max-miss must be positive");
    ptm::SphereOptions opt;
    opt.minContrast = a.getDouble("min-contrast", opt.minContrast);
    if (!(opt.minContrast >= 0 && opt.minContrast <= 1)) throw UsageError("--min-contrast: a fraction in 0..1");
    FilePlan files;
    files.output(out, "-o", kLightsOutput);
    if (diagnostic) files.output(*diagnostic, "--diagnostic", kImageOutput);
    if (lpOut) files.output(*lpOut, "--lp", kLpOutput);
    std::vector<std::vector<std::string>> paths;
    for (const auto& s : specs) {
        paths.push_back(listPhotos(s.dir));
        if (paths.back().empty()) throw ptm::Error("no photos found", s.dir);
        if (paths.back().size() != paths[0].size())
            throw ptm::Error("holds " + std::to_string(paths.back().size()) + " photos but " + specs[0].dir +
                                 " holds " + std::to_string(paths[0].size()) +
                                 ": every sphere needs a photo of every light",
                             s.dir);
        for (const auto& p : paths.back()) files.input(p, "photo");
        if (!s.mask.empty()) files.input(s.mask, "mask");
    }
    files.check();
    // Each folder decoded once (two spheres may share the photos).
    std::map<std::string, std::vector<Image>> loaded;
    std::vector<ptm::ImageView> allViews;
    std::vector<ptm::SphereHighlights> spheres;
    int w = 0, h = 0;
    for (std::size_t k = 0; k < specs.size(); ++k) {
        auto& images = loaded[specs[k].dir];
        if (images.empty())
            for (const auto& p : paths[k]) {
                images.push_back(loadImage(p));
                allViews.push_back(images.back().view());
            }
        if (k == 0) w = images[0].width, h = images[0].height;
        for (std::size_t i = 0; i < images.size(); ++i)
            if (images[i].width != w || images[i].height != h)
                throw ptm::Error("size differs from " + paths[0][0], paths[k][i]);
        ptm::SphereHighlights s;
        if (specs[k].circle) {
            s.circle = *specs[k].circle;
        } else if (!specs[k].mask.empty()) {
            const Image mask = loadImage(specs[k].mask);
            if (mask.width != w || mask.height != h)
                throw ptm::Error("the mask's size differs from the photos'", specs[k].mask);
            s.circle = ptm::circleFromMask(mask.view());
        } else {
            std::vector<ptm::ImageView> views;
            for (const auto& im : images) views.push_back(im.view());
            try {
                s.circle = ptm::findSphere(views);
            } catch (const ptm::Error& e) {
                throw ptm::Error(e.reason(), specs[k].dir, "sphere");
            }
        }
        for (const auto& im : images) s.highlights.push_back(ptm::findHighlight(im.view(), s.circle, opt));
        if (!a.quiet())
            std::fprintf(stderr, "lights: sphere %zu (%s): circle (%.1f, %.1f), r %.1f\n", k, specs[k].dir.c_str(),
                         s.circle.x, s.circle.y, s.circle.r);
        spheres.push_back(std::move(s));
    }
    const std::size_t n = paths[0].size();
    ptm::Dome dome;
    dome.imageWidth = imageWidth;
    std::vector<ptm::LampFromRays> lamps;
    std::string failures;
    if (specs.size() == 1) {
        dome.lightConfiguration = ptm::DomeLights::Directional;
        for (std::size_t i = 0; i < n; ++i) {
            const auto& hl = spheres[0].highlights[i];
            if (!hl.found) failures += "\n  light " + std::to_string(i) + " (" + paths[0][i] + "): " + hl.reason;
            dome.directions.push_back(hl.light);
        }
    } else {
        lamps = ptm::lampsFromSpheres(spheres, w, h, imageWidth, maxMiss);
        dome.lightConfiguration = ptm::DomeLights::Lights3d;
        for (std::size_t i = 0; i < n; ++i) {
            const auto& l = lamps[i];
            if (!a.quiet() && l.found)
                std::fprintf(stderr, "lights: light %-3zu %-24s (%.4f, %.4f, %.4f), %d rays, miss %.4g\n", i,
                             std::filesystem::path(paths[0][i]).filename().string().c_str(), double(l.position.x),
                             double(l.position.y), double(l.position.z), l.rays, l.missDistance);
            if (!l.found) failures += "\n  light " + std::to_string(i) + " (" + paths[0][i] + "): " + l.reason;
            dome.positions3d.push_back(l.position);
            dome.directions.push_back(ptm::normalized(l.position));
        }
    }
    if (diagnostic) {
        const ptm::Image8 d = lamps.empty() ? ptm::sphereDiagnostic(allViews, spheres[0].circle, spheres[0].highlights)
                                            : ptm::spheresDiagnostic(allViews, spheres, lamps, imageWidth);
        writeImage8(*diagnostic, d.width, d.height, 3, d.pixels.data());
    }
    if (!failures.empty()) throw ptm::Error("no position for these lights (nothing written):" + failures, specs[0].dir);
    ptm::writeDome(out, dome);
    if (lpOut) {
        std::vector<ptm::LightEntry> entries;
        const std::filesystem::path lpDir = std::filesystem::absolute(*lpOut).parent_path();
        for (std::size_t i = 0; i < n; ++i)
            entries.push_back({std::filesystem::relative(std::filesystem::absolute(paths[0][i]), lpDir).string(),
                               paths[0][i], dome.directions[i]});
        ptm::writeLp(*lpOut, entries);
    }
    if (!a.quiet()) std::fprintf(stderr, "lights: %zu lights from %zu sphere(s) -> %s\n", n, specs.size(), out.c_str());
    return 0;
}

int runLights(const Args& a) {
    if (a.getAll("sphere").size() > 1 || fileExtension(a.get("output", "")) == "dome")
        return runSpheres(a, sphereSpecs(a));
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
        if (circle || !maskPath.empty())
            throw UsageError("--region searches for the sphere: do not combine it with --circle or --mask");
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
            std::fprintf(stderr,
                         "lights: no mask: sphere found at (%.1f, %.1f), r %.1f (check the --diagnostic picture)\n",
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
        std::fprintf(stderr, "lights: %zu lights (circle %.1f, %.1f, r %.1f) -> %s\n", entries.size(), circle->x,
                     circle->y, circle->r, out.c_str());
    return entries.size() == paths.size() ? 0 : 1;
}

Command makeLightsCommand() {
    Command c;
    c.name = "lights";
    c.summary = "light directions from photos of a chrome sphere (.lp)";
    c.usage =
        "ptmkit lights --sphere DIR [--mask m.png | --circle x,y,r | --region x,y,w,h] -o lights.lp\n"
        "              [--diagnostic d.png]\n"
        "ptmkit lights --sphere A [--mask MA | --circle ...] --sphere B [--mask MB | ...] ... -o lights.dome\n"
        "              [--lp lights.lp] [--image-width W] [--max-miss F] [--diagnostic d.png]\n\n"
        "The photos of DIR (natural order, *mask* files left out) show a mirror sphere under each light.\n"
        "The sphere is given by a mask image (default: the folder's *mask* image) or its circle in pixels;\n"
        "without either (or with --region) it is searched for: the circle whose rim shows best in the\n"
        "photos (check it on the --diagnostic picture).\n"
        "Each photo's highlight is located (adaptive threshold, brightest blob) and reflected (viewer +z;\n"
        "--focal for a perspective camera). Photos without a clear highlight are reported and left out\n"
        "(exit code 1 then, the .lp is still written when 6 or more remain).\n"
        "With two or more spheres (each --mask or --circle applies to the --sphere before it; photo i of\n"
        "every folder under light i; the spheres rest on the object plane) each lamp's position is where the\n"
        "reflected rays of its highlights meet, written to a .dome (lights3d; units of --image-width, default\n"
        "1 = image widths; --lp also writes the photos' .lp). A light whose rays miss by more than --max-miss\n"
        "(default 0.02) of its distance, or that shows on fewer than 2 spheres, is an error: nothing is\n"
        "written. One sphere with -o x.dome writes its directions (directional).";
    c.options = {
        {"sphere", true, "folder of sphere photos (repeat for several spheres)", "DIR", 0, true},
        {"mask", true, "mask image of the sphere (of the --sphere before it)", "FILE", 0, true},
        {"circle", true, "the sphere's circle in pixels (x right, y down)", "X,Y,R", 0, true},
        {"region", true, "search for the sphere inside this rectangle (pixels)", "X,Y,W,H"},
        {"output", true, "output .lp, or .dome (positions from several spheres)", "FILE", 'o'},
        {"lp", true, "with a .dome output: also write the photos' .lp (directions from the image centre)", "FILE"},
        {"image-width", true, "the photos' width on the object plane, the .dome's unit (default 1)", "W"},
        {"max-miss", true, "largest miss of a lamp's rays, as a fraction of its distance (default 0.02)", "F"},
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
