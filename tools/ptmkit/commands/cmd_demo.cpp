// SPDX-License-Identifier: Apache-2.0
// `ptmkit demo`: the main job. Makes its own capture (a procedural pebble material photographed
// under 40 lights with shadows), fits a PTM, synthesizes a larger tileable PTM from it, relights
// both, and renders the paper's Figure-1 comparison (the synthesized PTM on a sphere vs the same
// sphere with a conventional texture whose lighting is baked in). Writes PNGs, the PTMs and an
// index.html contact sheet with captions and timings.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli.hpp"
#include "file_plan.hpp"
#include "image_load.hpp"
#include "image_save.hpp"
#include "ptm/error.hpp"
#include "ptm/fit.hpp"
#include "ptm/file_io.hpp"
#include "ptm/format.hpp"
#include "ptm/lights.hpp"
#include "ptm/relight.hpp"
#include "ptm/render.hpp"
#include "ptm/synth.hpp"

namespace ptmkit {
namespace {

namespace fs = std::filesystem;

struct Timer {
    std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
    double seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); }
};

/// The contact sheet: sections of captioned pictures, and a table of timings.
class ContactSheet {
public:
    void section(const std::string& title, const std::string& text) {
        html_ << "</div>\n<h2>" << title << "</h2>\n<p>" << text << "</p>\n<div class=\"row\">\n";
    }
    void picture(const std::string& file, const std::string& caption, int displayWidth) {
        html_ << "<figure><img src=\"" << file << "\" width=\"" << displayWidth << "\"><figcaption>" << caption
              << "</figcaption></figure>\n";
    }
    explicit ContactSheet(bool quiet) : quiet_(quiet) {}
    void timing(const std::string& step, double seconds) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.2f s", seconds);
        timings_ << "<tr><td>" << step << "</td><td>" << buf << "</td></tr>\n";
        if (!quiet_) std::fprintf(stderr, "  %-44s %s\n", step.c_str(), buf);
    }
    std::string page(const std::string& subtitle) const {
        std::ostringstream out;
        out << "<!doctype html>\n<html><head><meta charset=\"utf-8\"><title>ptmkit demo</title>\n<style>"
               "body{font-family:sans-serif;background:#1b1b1d;color:#ddd;margin:2em;max-width:1400px}"
               "h1{font-weight:normal}h2{font-weight:normal;border-bottom:1px solid #444;margin-top:2em}"
               ".row{display:flex;flex-wrap:wrap;gap:12px}figure{margin:0}figcaption{font-size:13px;color:#aaa;"
               "max-width:300px}img{image-rendering:pixelated;display:block}td{padding:2px 12px}"
               "</style></head><body>\n<h1>ptmkit demo: reflectance-function texture synthesis</h1>\n<p>"
            << subtitle << "</p>\n<div>" << html_.str() << "</div>\n<h2>Timings</h2>\n<table>" << timings_.str()
            << "</table>\n</body></html>\n";
        return out.str();
    }

private:
    std::ostringstream html_, timings_;
    bool quiet_ = false;
};

std::string lightLabel(ptm::Vec3 l) {
    char buf[96];
    const double elevation = std::asin(std::clamp(double(l.z), -1.0, 1.0)) * 180.0 / M_PI;
    const double azimuth = std::atan2(double(l.y), double(l.x)) * 180.0 / M_PI;
    std::snprintf(buf, sizeof buf, "light azimuth %.0f°, elevation %.0f°", azimuth, elevation);
    return buf;
}

ptm::Vec3 lightFromAngles(double azimuthDeg, double elevationDeg) {
    const double a = azimuthDeg * M_PI / 180.0, e = elevationDeg * M_PI / 180.0;
    return {float(std::cos(e) * std::cos(a)), float(std::cos(e) * std::sin(a)), float(std::sin(e))};
}

/// Repeats an RGB image nx x ny times (shows whether a tileable texture really tiles).
std::vector<std::uint8_t> tile(const std::vector<std::uint8_t>& img, int w, int h, int nx, int ny) {
    std::vector<std::uint8_t> out(std::size_t(w) * nx * h * ny * 3);
    for (int y = 0; y < h * ny; ++y)
        for (int x = 0; x < w * nx; ++x)
            for (int c = 0; c < 3; ++c)
                out[(std::size_t(y) * w * nx + x) * 3 + c] = img[(std::size_t(y % h) * w + (x % w)) * 3 + c];
    return out;
}

/// Two images of equal height side by side with a gap.
std::vector<std::uint8_t> sideBySide(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b, int w,
                                     int h, int gap, int& outWidth) {
    outWidth = 2 * w + gap;
    std::vector<std::uint8_t> out(std::size_t(outWidth) * h * 3, 27);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            for (int c = 0; c < 3; ++c) {
                out[(std::size_t(y) * outWidth + x) * 3 + c] = a[(std::size_t(y) * w + x) * 3 + c];
                out[(std::size_t(y) * outWidth + x + w + gap) * 3 + c] = b[(std::size_t(y) * w + x) * 3 + c];
            }
    return out;
}

/// The photos a PTM is fitted from.
struct Capture {
    std::vector<ptm::Vec3> lights;
    std::vector<ptm::ImageView> views;
    std::vector<std::vector<std::uint8_t>> rendered;  ///< pixels of a procedural capture
    std::vector<Image> loaded;                        ///< pixels of a real capture
    std::string description;
};

Capture renderCapture(int size, int lightCount, std::uint64_t seed, const ptm::Exec& exec) {
    Capture c;
    const ptm::Relief relief = ptm::pebbleRelief(size, size, std::uint32_t(seed));
    c.lights = ptm::spiralDomeLights(lightCount);
    for (const auto& l : c.lights) c.rendered.push_back(ptm::photographRelief(relief, l, 0.04f, exec));
    for (const auto& p : c.rendered)
        c.views.push_back(ptm::ImageView::packed(p.data(), size, size, 3, ptm::SampleType::U8));
    c.description =
        "A procedural relief material (pebbles on grainy sand: a height field with albedo variation) "
        "photographed by a fixed camera under " +
        std::to_string(lightCount) + " lights spread over the hemisphere, with Lambertian shading and cast shadows.";
    return c;
}

Capture loadCapture(const Args& args, const std::vector<ptm::LightEntry>& entries) {
    const std::string dir = *args.get("capture");
    const std::string lp = args.require("lp");
    Capture c;
    for (const ptm::LightEntry& e : entries) {
        c.lights.push_back(e.direction);
        c.loaded.push_back(loadImage(e.path));
    }
    for (const auto& img : c.loaded) c.views.push_back(img.view());
    c.description = "Real photographs: " + std::to_string(c.lights.size()) + " images listed in " + lp + " (" + dir +
                    "), lights from the .lp file.";
    return c;
}

/// The part of the fitted PTM that synthesis starts from: --crop x,y,w,h, or the whole PTM when it
/// is small, else a centred square of `size` pixels.
ptm::Ptm exampleRegion(const ptm::Ptm& fitted, const Args& args, int size) {
    if (auto crop = args.get("crop")) {
        const auto n = parseNumberList(*crop, "--crop");
        if (n.size() != 4) throw UsageError("--crop: expected x,y,w,h");
        return ptm::crop(fitted, int(n[0]), int(n[1]), int(n[2]), int(n[3]));
    }
    if (fitted.width() <= size && fitted.height() <= size) return fitted;
    const int w = std::min(size, fitted.width()), h = std::min(size, fitted.height());
    return ptm::crop(fitted, (fitted.width() - w) / 2, (fitted.height() - h) / 2, w, h);
}

// The photos of an n-photo capture the contact sheet shows.
std::vector<int> shownPhotos(int n) { return {0, n / 4, n / 2, n - 1}; }

// Every name the demo writes into its folder (FilePlan checks none of them is an input).
std::vector<std::string> demoOutputNames(int photos) {
    std::vector<std::string> names{"example.ptm", "synthesized.ptm", "synth_tiled.png", "figure1.png", "index.html"};
    for (int i : shownPhotos(photos)) names.push_back("capture_" + std::to_string(i) + ".png");
    for (const char* stem : {"example_relit_", "synth_relit_", "sphere_"})
        for (int i = 0; i < 4; ++i) names.push_back(stem + std::to_string(i) + ".png");
    return names;
}

int runDemo(const Args& args) {
    const fs::path out = args.get("out", "demo-out");
    const int exampleSize = args.getInt("example-size", 256);
    const auto outputSize = args.getSize("size").value_or(std::make_pair(512, 512));
    const int lightCount = args.getInt("lights", 40);
    const auto seed = std::uint64_t(args.getInt("seed", 1));
    if (exampleSize < 64 || exampleSize > 2048) throw UsageError("--example-size must be 64..2048");
    if (lightCount < 6 || lightCount > 1000) throw UsageError("--lights must be 6..1000");
    FilePlan files;
    std::vector<ptm::LightEntry> photos;  // with --capture: the .lp's photos
    if (args.get("capture")) {
        const std::string lp = args.require("lp");
        files.input(lp, "--lp");
        photos = ptm::readLp(lp);
        for (const ptm::LightEntry& e : photos) files.input(e.path, "photo");
    }
    for (const std::string& name : demoOutputNames(args.get("capture") ? int(photos.size()) : lightCount))
        files.outputInFolder(out.string(), name, "--out", kFolderFileOutput);
    files.check();
    fs::create_directories(out);
    const bool quiet = args.quiet();
    ptm::Exec exec;
    exec.threads = args.threads();
    Timer total;
    ContactSheet sheet(quiet);
    auto save = [&](const std::string& name, int w, int h, const std::vector<std::uint8_t>& rgb) {
        writeImage8((out / name).string(), w, h, 3, rgb.data());
    };

    // 1. The capture: the procedural material photographed under a dome of lights, or real photos.
    if (!quiet) std::fprintf(stderr, "ptmkit demo: writing to %s\n", out.string().c_str());
    Timer t;
    Capture capture =
        args.get("capture") ? loadCapture(args, photos) : renderCapture(exampleSize, lightCount, seed, exec);
    const int lightsUsed = int(capture.lights.size());
    const double captureSeconds = t.seconds();
    sheet.section("1. The capture", capture.description);
    for (int i : shownPhotos(lightsUsed)) {
        const std::string name = "capture_" + std::to_string(i) + ".png";
        const ptm::ImageView v = capture.views[std::size_t(i)];
        if (v.type == ptm::SampleType::U8 && v.channels == 3) {
            writeImage8((out / name).string(), v.width, v.height, 3, static_cast<const std::uint8_t*>(v.data));
            sheet.picture(name, "photo " + std::to_string(i) + ": " + lightLabel(capture.lights[std::size_t(i)]), 256);
        }
    }
    sheet.timing(std::string(args.get("capture") ? "load" : "render") + " the capture (" + std::to_string(lightsUsed) +
                     " photos)",
                 captureSeconds);

    // 2. Fit a PTM.
    t = Timer();
    ptm::FitOptions fitOptions;
    fitOptions.kind = ptm::Kind::Lrgb;
    fitOptions.exec = exec;
    const ptm::Ptm fitted = ptm::fitPtm(capture.views, capture.lights, fitOptions);
    const double fitSeconds = t.seconds();
    const ptm::FitReport report = ptm::evaluateFit(fitted, capture.views, capture.lights, fitOptions);
    const ptm::Ptm example = exampleRegion(fitted, args, exampleSize);
    ptm::writePtm((out / "example.ptm").string(), example);
    char rmse[160];
    std::snprintf(rmse, sizeof rmse,
                  "RMSE of the PTM relit at the %d capture lights: %.2f levels of 255 (the "
                  "biquadratic cannot hold cast shadows, which is most of that error).",
                  lightsUsed, report.rmse * 255.0);
    sheet.section("2. The fitted PTM (example.ptm)", std::string("An LRGB PTM fitted by least squares. ") + rmse);
    const ptm::Vec3 showLights[4] = {lightFromAngles(150, 35), lightFromAngles(30, 35), lightFromAngles(-90, 30),
                                     lightFromAngles(0, 85)};
    for (int i = 0; i < 4; ++i) {
        const std::string name = "example_relit_" + std::to_string(i) + ".png";
        save(name, example.width(), example.height(), ptm::relight8(example, showLights[i], {}, exec).pixels);
        sheet.picture(name, "example relit: " + lightLabel(showLights[i]), 256);
    }
    sheet.timing("fit the PTM", fitSeconds);

    // 3. Synthesize a larger tileable PTM.
    t = Timer();
    ptm::SynthesisParams params;
    params.seed = seed;
    params.tileable = true;
    params.block = std::max(16, std::min(example.width(), example.height()) / 8);
    params.exec = exec;
    Progress progress("synthesizing", quiet);
    params.exec.progress = progress.callback();
    const ptm::SynthesisResult synth = ptm::synthesize(example, outputSize.first, outputSize.second, params);
    progress.done();
    const double synthSeconds = t.seconds();
    ptm::writePtm((out / "synthesized.ptm").string(), synth.ptm);
    const int W = outputSize.first, H = outputSize.second;
    char synthText[400];
    std::snprintf(synthText, sizeof synthText,
                  "A %dx%d tileable PTM quilted from the example in the space of reflectance functions (blocks of "
                  "%d pixels, minimum-error cuts, exact fast search: %.1f%% of candidates rejected by the first "
                  "lower bound). Under every light it is the same material.",
                  W, H, params.block,
                  100.0 * (synth.stats.rejectedBySpectralBound +
                           (synth.stats.rejectedAtLevel.empty() ? 0.0 : synth.stats.rejectedAtLevel[0])));
    sheet.section("3. The synthesized PTM (synthesized.ptm)", synthText);
    for (int i = 0; i < 4; ++i) {
        const std::string name = "synth_relit_" + std::to_string(i) + ".png";
        save(name, W, H, ptm::relight8(synth.ptm, showLights[i], {}, exec).pixels);
        sheet.picture(name, "synthesized, relit: " + lightLabel(showLights[i]), 320);
    }
    {
        const auto relit = ptm::relight8(synth.ptm, showLights[0], {}, exec).pixels;
        save("synth_tiled.png", 2 * W, 2 * H, tile(relit, W, H, 2, 2));
        sheet.picture("synth_tiled.png", "2x2 copies of the synthesized PTM: no seams where they meet", 640);
    }
    sheet.timing("synthesize " + std::to_string(W) + "x" + std::to_string(H), synthSeconds);

    // 4. Figure 1: the PTM on a sphere vs a conventional texture.
    t = Timer();
    ptm::SphereRender sphere;
    sphere.size = 320;
    sphere.repeatU = 2;
    sphere.repeatV = 1;
    const ptm::Vec3 baked = lightFromAngles(135, 45);  // the lighting a photograph would bake in
    sheet.section("4. On a sphere: reflectance texture vs conventional texture (the paper's Figure 1)",
                  "Left of each pair: the synthesized PTM, every point relit with the light in its own tangent "
                  "frame. Right: a conventional texture, the same PTM relit once (" +
                      lightLabel(baked) +
                      ") and shaded by the sphere. The conventional texture shows its baked highlights and shadows "
                      "on the side facing away from the light; the PTM's shading follows the light.");
    const ptm::Vec3 sphereLights[4] = {lightFromAngles(0, 10), lightFromAngles(180, 10), lightFromAngles(90, 40),
                                       lightFromAngles(-45, 60)};
    for (int i = 0; i < 4; ++i) {
        const auto a = ptm::renderSpherePtm(synth.ptm, sphereLights[i], sphere, exec).pixels;
        const auto b = ptm::renderSphereConventional(synth.ptm, baked, sphereLights[i], sphere, exec).pixels;
        int w = 0;
        const auto pair = sideBySide(a, b, sphere.size, sphere.size, 8, w);
        const std::string name = "sphere_" + std::to_string(i) + ".png";
        save(name, w, sphere.size, pair);
        sheet.picture(name, "PTM (left) vs conventional (right): " + lightLabel(sphereLights[i]), w);
        if (i == 0) save("figure1.png", w, sphere.size, pair);
    }
    sheet.timing("render 8 spheres", t.seconds());
    sheet.timing("total", total.seconds());

    const std::string page = sheet.page(
        "Everything here was made by <code>ptmkit demo</code> from nothing but code: "
        "open the PTMs with <code>ptmkit view</code> to relight them interactively.");
    ptm::writeFileAtomically((out / "index.html").string(),
                             std::span(reinterpret_cast<const std::uint8_t*>(page.data()), page.size()));
    if (!quiet)
        std::printf("ptmkit demo: done in %.1f s. Open %s\n", total.seconds(), (out / "index.html").string().c_str());
    return 0;
}

Command makeDemoCommand() {
    Command c;
    c.name = "demo";
    c.summary = "the main job: capture, fit, synthesize, relight, compare on a sphere (no data needed)";
    c.usage =
        "ptmkit demo [--out DIR] [--size WxH] [--example-size N] [--lights N] [--seed S]\n"
        "       ptmkit demo --capture DIR --lp LIGHTS.lp [--crop x,y,w,h] [--out DIR] [--size WxH]\n\n"
        "Renders a procedural pebble material under N lights, fits a PTM, synthesizes a tileable PTM of\n"
        "WxH, relights both and renders the paper's Figure-1 comparison. Writes DIR/index.html.\n"
        "With --capture, the same pipeline runs on real photos and their .lp file.";
    c.options = {{"out", true, "output folder (default demo-out)", "DIR"},
                 {"size", true, "synthesized size (default 512x512)", "WxH"},
                 {"example-size", true, "size of the rendered capture (default 256)", "N"},
                 {"lights", true, "number of lights of the capture (default 40)", "N"},
                 {"seed", true, "seed of the material and of the synthesis (default 1)", "S"},
                 {"capture", true, "run on real photos instead (with --lp)", "DIR"},
                 {"lp", true, "light directions of the real photos", "FILE"},
                 {"crop", true, "region of the fitted PTM used as the synthesis example", "x,y,w,h"}};
    c.run = runDemo;
    return c;
}

}  // namespace

PTMKIT_COMMAND(makeDemoCommand)

}  // namespace ptmkit
