// SPDX-License-Identifier: Apache-2.0
// ptmkit fit: PTM from photos and their light directions (.lp), streamed band by band so memory
// stays at the output PTM plus two bands of each photo (see docs/fitting.md).
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <span>
#include <algorithm>
#include <memory>
#include <optional>

#include "cli.hpp"
#include "file_plan.hpp"
#include "ptm/photo_io.hpp"
#include "image_save.hpp"
#include "inputs.hpp"
#include "ptm/error.hpp"
#include "ptm/fit.hpp"
#include "ptm/format.hpp"
#include "ptm/hsh_fit.hpp"
#include "ptm/lights.hpp"

namespace ptmkit {
namespace {

struct Photos {
    std::string lp;
    std::vector<std::string> paths;
    std::vector<ptm::Vec3> lights;
    std::string dome;  // the .dome file giving the geometry, if any
    /// Lamps at finite distance (--dome with positions, --dome-radius); none = distant lights.
    std::optional<ptm::NearLights> nearLights;
    std::vector<std::array<float, 3>> colourGains;  // the dome's ledAdjust
};

// --dome FILE or --dome-radius R[:OFFSET]: the geometry of the .lp's lights (same count, same
// order). A directional dome's directions replace the .lp's; its ledAdjust become colour gains.
void applyDome(const Args& a, Photos& p) {
    if (a.has("dome") && a.has("dome-radius")) throw UsageError("--dome and --dome-radius: give one of them");
    if (auto path = a.get("dome")) {
        p.dome = *path;
        const ptm::Dome dome = ptm::readDome(*path);
        try {
            p.nearLights = ptm::domeNearLights(dome, p.lights.size(), *path);
        } catch (const ptm::Error& e) {
            throw ptm::Error(e.reason() + " (" + std::to_string(p.lights.size()) + " lights in " + p.lp + ")", *path,
                             e.field());
        }
        p.colourGains = dome.ledAdjust;
        if (!p.nearLights && !dome.directions.empty()) p.lights = dome.directions;
    } else if (auto r = a.get("dome-radius")) {
        std::string list = *r;
        std::replace(list.begin(), list.end(), ':', ',');
        const auto v = parseNumberList(list, "--dome-radius");
        if (v.empty() || v.size() > 2 || !(v[0] > 0))
            throw UsageError("--dome-radius: expected R or R:OFFSET in image widths, R > 0, got '" + *r + "'");
        p.nearLights =
            ptm::domeNearLights(ptm::sphericalDome(p.lights, v[0], v.size() > 1 ? v[1] : 0.0), p.lights.size(), p.lp);
    }
}

// The photos and lights: the .lp's own names, or (with a folder) the folder's photos in natural
// order paired with the .lp's lights in order.
Photos gatherPhotos(const Args& a) {
    std::string lp = a.get("lp", "");
    const auto& pos = a.positionals();
    if (pos.size() > 1) throw UsageError("expected at most one folder of photos");
    if (lp.empty()) {
        if (pos.empty()) throw UsageError("missing --lp (or a folder holding exactly one .lp file)");
        std::vector<std::string> found;
        for (const auto& e : std::filesystem::directory_iterator(pos[0]))
            if (e.path().extension() == ".lp") found.push_back(e.path().string());
        if (found.size() != 1)
            throw UsageError(pos[0] + " holds " + std::to_string(found.size()) + " .lp files; name one with --lp");
        lp = found[0];
    }
    Photos p;
    p.lp = lp;
    const auto entries = ptm::readLp(lp, pos.empty());
    for (const auto& e : entries) p.lights.push_back(e.direction), p.paths.push_back(e.path);
    // Degenerate light sets are reported against the .lp file, before any photo is opened.
    try {
        ptm::checkLights(p.lights);
    } catch (const ptm::Error& e) {
        throw ptm::Error(e.reason(), lp, "lights");
    }
    if (!pos.empty()) {
        p.paths = ptm::photo_io::listPhotos(pos[0]);
        if (p.paths.size() != entries.size())
            throw ptm::Error(pos[0] + " holds " + std::to_string(p.paths.size()) + " photos but " + lp + " has " +
                             std::to_string(entries.size()) + " lights");
    }
    applyDome(a, p);
    return p;
}

using ptm::photo_io::PhotoStack;

// The photos streamed band by band (photo_io::streamPhotos) on the --threads workers, feeding
// the progress bar.
void streamBands(PhotoStack& stack, int threads, Progress& progress,
                 const std::function<void(std::span<const ptm::ImageView>, int)>& consume) {
    ptm::Exec exec;
    exec.threads = threads;
    exec.progress = progress.callback();
    ptm::photo_io::streamPhotos(stack, exec, consume);
}

// The fit holds the PTM as floats and then its encoding: a photo set too large for this machine
// is refused naming the memory it needs, not with a bare std::bad_alloc (or the OOM killer).
double fitBytes(int w, int h, ptm::PtmFormat kind) {
    return double(w) * h * (kind == ptm::PtmFormat::Rgb ? 18 : 9) * (sizeof(float) + 1);
}

std::string fitMemoryMessage(int w, int h, ptm::PtmFormat kind) {
    char buf[160];
    std::snprintf(buf, sizeof buf, "a %dx%d %s fit needs about %.1f GiB of memory", w, h,
                  kind == ptm::PtmFormat::Rgb ? "RGB" : "LRGB", fitBytes(w, h, kind) / double(1 << 30));
    return buf;
}

void checkFitMemory(int w, int h, ptm::PtmFormat kind, const std::string& photo) {
    const double have = double(::sysconf(_SC_PHYS_PAGES)) * double(::sysconf(_SC_PAGESIZE));
    if (have > 0 && fitBytes(w, h, kind) > have)
        throw ptm::Error(fitMemoryMessage(w, h, kind) + " (the size of this photo); this machine has " +
                             std::to_string(int(have / double(1 << 30))) + " GiB",
                         photo);
}

ptm::Rect parseRect(const std::string& text) {
    const auto v = parseNumberList(text, "--white-patch");
    if (v.size() != 4 || v[2] < 1 || v[3] < 1)
        throw UsageError("--white-patch: expected x,y,width,height in pixels, got '" + text + "'");
    return {int(v[0]), int(v[1]), int(v[2]), int(v[3])};
}

// One row per photo and the total, in 8-bit levels: the file as written and, when given, the
// float model it was written from.
void printReport(const Photos& photos, const ptm::FitReport& file, const ptm::FitReport* model, bool loo) {
    std::printf("%-40s %12s%s%s\n", "photo", "file/255", model ? "    model/255" : "",
                loo ? (model ? "  leave-one-out file/255  model/255" : "  leave-one-out file/255") : "");
    const auto row = [&](const std::string& name, double f, double m, double looFile, double looModel) {
        std::printf("%-40s %12.3f", name.c_str(), f * 255);
        if (model) std::printf(" %12.3f", m * 255);
        if (loo) std::printf("  %22.3f", looFile * 255);
        if (loo && model) std::printf(" %10.3f", looModel * 255);
        std::printf("\n");
    };
    for (std::size_t k = 0; k < photos.paths.size(); ++k)
        row(std::filesystem::path(photos.paths[k]).filename().string(), file.imageRmse[k],
            model ? model->imageRmse[k] : 0, loo ? file.leaveOneOutRmse[k] : 0,
            loo && model ? model->leaveOneOutRmse[k] : 0);
    row("all", file.rmse, model ? model->rmse : 0, file.leaveOneOutTotal, model ? model->leaveOneOutTotal : 0);
}

void writeErrorImage(const std::string& path, const ptm::FitReport& r) {
    FloatImage e;
    e.width = r.width, e.height = r.height, e.channels = 1;
    e.pixels = r.errorImage;
    e.channelNames = {"Y"};
    writeImage(path, e, 8);
}

// --format hsh: an HSH .rti from the same stream of photos; --report judges the file as
// written (read back), relit at each light.
int fitHshFile(const Args& a, const Photos& photos, std::unique_ptr<PhotoStack> stack, const ptm::FitParams& ptmParams,
               const std::string& out) {
    ptm::HshFitParams opt;
    static_cast<ptm::FitSampleParams&>(opt) = ptmParams;  // trims, linearize, gains, near lights
    opt.order = a.getInt("order", 3);
    opt.exec.threads = a.threads();  // finish(), which chooses ridge and ranges, runs after the decoding
    const int w = stack->width(), h = stack->height(), n = int(photos.paths.size());
    ptm::HshFitter fitter(w, h, photos.lights, opt);
    ptm::HshFitSummary fit;  // the file is written as its bytes are made: never held whole
    {
        Progress progress("fitting HSH to " + std::to_string(n) + " photos", a.quiet());
        streamBands(*stack, a.threads(), progress,
                    [&](std::span<const ptm::ImageView> views, int y) { fitter.addAll(views, y); });
        stack.reset();
        fit = fitter.finishFile(out);
    }
    if (!a.quiet())
        std::fprintf(stderr, "fit: %d photos %dx%d -> %s (HSH order %d, ridge %g, %s samples)\n", n, w, h, out.c_str(),
                     opt.order, fit.ridge, opt.linearize ? "linear" : "sRGB");
    const auto errorImage = a.get("error-image");
    if (!a.has("report") && !errorImage) return 0;
    const ptm::Rti written = ptm::readRti(out);
    ptm::HshEvaluator evaluator(written, photos.lights, opt, bool(errorImage));
    PhotoStack again(photos.paths);
    {
        Progress progress("evaluating", a.quiet());
        streamBands(again, a.threads(), progress, [&](std::span<const ptm::ImageView> views, int y) {
            for (int i = 0; i < n; ++i) evaluator.add(i, views[std::size_t(i)], y);
        });
    }
    const ptm::FitReport r = evaluator.report();
    if (a.has("report")) printReport(photos, r, nullptr, false);
    if (errorImage) writeErrorImage(*errorImage, r);
    return 0;
}

int runFit(const Args& a) {
    const std::string out = a.require("output");
    // An .rti output is HSH unless told otherwise.
    const std::string format = a.get("format", fileExtension(out) == "rti" ? "hsh" : "lrgb");
    if (format != "lrgb" && format != "rgb" && format != "hsh")
        throw UsageError("--format: expected lrgb, rgb or hsh, got '" + format + "'");
    const bool hsh = format == "hsh";
    if (hsh && fileExtension(out) != "rti")
        throw UsageError("--format hsh writes an HSH .rti file: name the output *.rti");
    if (!hsh && fileExtension(out) == "rti") throw UsageError("an .rti output is HSH: use --format hsh");
    if (!hsh && a.has("order")) throw UsageError("--order applies to --format hsh");
    if (hsh && (a.has("jpeg") || a.has("leave-one-out")))
        throw UsageError("--jpeg and --leave-one-out apply to PTM fits, not --format hsh");
    if (hsh && a.getInt("order", 3) != 2 && a.getInt("order", 3) != 3) throw UsageError("--order: 2 or 3");
    ptm::FitParams opt;
    opt.kind = format == "rgb" ? ptm::PtmFormat::Rgb : ptm::PtmFormat::Lrgb;
    const int trim = a.getInt("trim", 0);
    opt.trimDark = a.getInt("trim-dark", trim);
    opt.trimBright = a.getInt("trim-bright", trim);
    opt.linearize = a.has("linear");
    ptm::WriteParams wopt;
    if (a.has("jpeg")) {
        if (opt.kind != ptm::PtmFormat::Lrgb)
            throw UsageError("--jpeg writes PTM_FORMAT_JPEG_LRGB: use it with --format lrgb");
        wopt.format = ptm::FileFormat::JpegLrgb;
        wopt.jpegQuality = a.getInt("jpeg", 95);
        if (wopt.jpegQuality < 1 || wopt.jpegQuality > 100) throw UsageError("--jpeg: quality must be 1..100");
    }
    const bool loo = a.has("leave-one-out"), report = a.has("report") || loo;
    const auto errorImage = a.get("error-image");
    FilePlan files;
    files.output(out, "-o", hsh ? kRtiOutput : wopt.format == ptm::FileFormat::JpegLrgb ? kPtmFileOutput : kPtmOutput);
    if (errorImage) files.output(*errorImage, "--error-image", kImageOutput);
    if (auto patch = a.get("white-patch")) parseRect(*patch);
    // Everything is checked before decoding: lights, files, sizes.
    const Photos photos = gatherPhotos(a);
    files.input(photos.lp, ".lp");
    if (!photos.dome.empty()) files.input(photos.dome, ".dome");
    const bool near = bool(photos.nearLights);
    if (near && (report || errorImage || opt.trimDark > 0 || opt.trimBright > 0 || a.has("white-patch")))
        throw UsageError(
            "--report, --leave-one-out, --error-image, --trim and --white-patch are not "
            "available with near lights (--dome with positions, --dome-radius)");
    if (hsh && !photos.colourGains.empty())
        throw UsageError("--format hsh does not take the dome's ledAdjust gains yet: fit a PTM, or remove them");
    opt.colourGains = photos.colourGains;
    for (const auto& p : photos.paths) files.input(p, "photo");
    files.check();
    // The fitter checks this too, but as a usage error, before any photo is opened.
    const int lightCount = int(photos.lights.size());
    if (opt.trimDark < 0 || opt.trimBright < 0 || lightCount - opt.trimDark - opt.trimBright < 6)
        throw UsageError("--trim/--trim-dark/--trim-bright: leaving out " + std::to_string(opt.trimDark) +
                         " dark and " + std::to_string(opt.trimBright) + " bright samples of " +
                         std::to_string(lightCount) + " leaves fewer than the 6 a PTM needs");
    opt.exec.threads = 1;  // the fit runs beside the decoders, which use the threads
    std::unique_ptr<PhotoStack> stack = std::make_unique<PhotoStack>(photos.paths);
    const int w = stack->width(), h = stack->height(), n = int(photos.paths.size());
    checkFitMemory(w, h, opt.kind, photos.paths[0]);
    if (near) {
        // Seen from every part of these photos the lamps must still determine a biquadratic.
        try {
            ptm::checkNearLights(*photos.nearLights, photos.lights.size(), w, h);
        } catch (const ptm::Error& e) {
            throw ptm::Error(e.reason(), photos.dome.empty() ? photos.lp : photos.dome, e.field());
        }
        opt.nearLights = photos.nearLights;
    }
    if (auto patch = a.get("white-patch")) {
        const ptm::Rect r = parseRect(*patch);
        std::vector<double> means;
        for (const auto& p : photos.paths) {
            auto rd = ptm::photo_io::openImage(p);
            if (r.x < 0 || r.y < 0 || r.x + r.width > w || r.y + r.height > h)
                throw UsageError("--white-patch lies outside the " + std::to_string(w) + "x" + std::to_string(h) +
                                 " photos");
            std::vector<std::uint8_t> rows(rd->rowBytes() * std::size_t(r.y + r.height));
            rd->readRows(rows.data(), r.y + r.height);  // only down to the patch
            means.push_back(ptm::regionMean(
                ptm::ImageView::packed(rows.data(), w, r.y + r.height, rd->channels(), rd->type()), r, opt.linearize));
        }
        opt.gains = ptm::gainsFromMeans(means, photos.lights);
    }
    if (hsh) return fitHshFile(a, photos, std::move(stack), opt, out);
    ptm::Ptm ptm;
    try {
        ptm::Fitter fitter(w, h, photos.lights, opt);
        Progress progress("fitting " + std::to_string(n) + " photos", a.quiet());
        streamBands(*stack, a.threads(), progress,
                    [&](std::span<const ptm::ImageView> views, int y) { fitter.addAll(views, y); });
        ptm = fitter.finish();
    } catch (const std::bad_alloc&) {
        throw ptm::Error(fitMemoryMessage(w, h, opt.kind) + ": out of memory", photos.paths[0]);
    }
    stack.reset();
    savePtm(out, ptm, wopt);
    if (!a.quiet())
        std::fprintf(stderr, "fit: %d photos %dx%d -> %s (%s, %s samples%s)\n", n, w, h, out.c_str(),
                     format == "rgb" ? "RGB" : "LRGB", ptm.attributes["ptm:colorspace"].c_str(),
                     near ? ", near lights" : "");
    if (!report && !errorImage) return 0;

    // Second pass: the file as written (read back by our reader, as any viewer reads it), relit
    // at each light against its photo, beside the float model it was written from.
    const ptm::Ptm written = loadPtm(out, a);
    ptm::FitEvaluator fileEvaluator(written, photos.lights, opt, loo, bool(errorImage));
    ptm::FitEvaluator modelEvaluator(ptm, photos.lights, opt, loo, false);
    PhotoStack again(photos.paths);
    {
        Progress progress("evaluating", a.quiet());
        streamBands(again, a.threads(), progress, [&](std::span<const ptm::ImageView> views, int y) {
            for (int i = 0; i < n; ++i) {
                fileEvaluator.add(i, views[std::size_t(i)], y);
                if (report) modelEvaluator.add(i, views[std::size_t(i)], y);
            }
        });
    }
    const ptm::FitReport r = fileEvaluator.report();
    if (report) {
        const ptm::FitReport m = modelEvaluator.report();
        printReport(photos, r, &m, loo);
    }
    if (errorImage) writeErrorImage(*errorImage, r);
    return 0;
}

Command makeFitCommand() {
    Command c;
    c.name = "fit";
    c.summary = "fit a PTM to photos taken under known lights";
    c.usage =
        "ptmkit fit --lp lights.lp [options] -o out.ptm\n"
        "       ptmkit fit DIR [--lp lights.lp] [options] -o out.ptm\n"
        "       ptmkit fit --lp lights.lp --format hsh [--order 2|3] [options] -o out.rti\n"
        "       ptmkit fit [DIR] --lp lights.lp --dome dome.dome | --dome-radius R[:OFFSET] [options] -o out.ptm\n\n"
        "With --lp only, the .lp names the photos (relative to its folder). With a folder DIR, its photos\n"
        "(natural order, files named *mask* left out) are paired in order with the .lp's lights, e.g.\n"
        "lights found on a chrome sphere applied to the object shot under the same lights.\n"
        "Photos: JPEG (EXIF orientation applied), PNG and TIFF 8/16-bit, PGM/PPM; others via OpenImageIO.\n"
        "--report prints the RMSE of the file as written, relit at each light, against its photo (in 8-bit\n"
        "levels), beside the float model's; --leave-one-out adds the error of each photo predicted by a fit\n"
        "without it (PTMs); --error-image shows the file's error.\n"
        "--format hsh fits hemispherical harmonics (RTIViewer's .rti), order 3 (9 terms per colour) by\n"
        "default; the ridge and byte ranges are chosen by the error of the file as written.\n"
        "--dome (relight's .dome JSON) gives the lights' geometry, in the .lp's order: with lamp positions\n"
        "(lights3d, or spherical: the directions on the dome's sphere) every pixel is fitted with its own\n"
        "light direction and the lamp's 1/d² falloff divided out; ledAdjust gains multiply each photo's\n"
        "channels. --dome-radius R puts the .lp's lights on a dome of radius R image widths around the\n"
        "image centre (OFFSET: the dome's centre above the object, in image widths), as relight-cli -3.";
    c.options = {
        {"lp", true, "light file: N, then 'name x y z' lines", "FILE"},
        {"dome", true, "relight .dome file: the lights' geometry (positions, gains) in the .lp's order", "FILE"},
        {"dome-radius", true, "lamps on a dome of radius R image widths (OFFSET: its centre's height)", "R[:OFFSET]"},
        {"output", true, "output .ptm, a coefficient image .exr/.tif, or .rti with --format hsh", "FILE", 'o'},
        {"format", true, "lrgb (default), rgb or hsh (default for an .rti output)", "KIND"},
        {"order", true, "HSH order: 2 (4 terms) or 3 (9 terms, default)", "N"},
        {"jpeg", true, "write PTM_FORMAT_JPEG_LRGB at this quality (1..100)", "Q"},
        {"trim", true, "leave out the K darkest and K brightest samples of each pixel", "K"},
        {"trim-dark", true, "darkest samples left out (overrides --trim)", "K"},
        {"trim-bright", true, "brightest samples left out (overrides --trim)", "K"},
        {"linear", false, "decode sRGB to linear light before fitting (default: fit the encoding)"},
        {"white-patch", true, "normalise each photo's light intensity by a flat white card at x,y,w,h", "RECT"},
        {"report", false, "print per-photo and overall RMSE"},
        {"leave-one-out", false, "also print the leave-one-out error of each photo"},
        {"error-image", true, "write the per-pixel RMS error (1 level = 1/255 in PNG)", "FILE"},
    };
    c.run = runFit;
    return c;
}

}  // namespace

PTMKIT_COMMAND(makeFitCommand)

}  // namespace ptmkit
