// ptmkit fit: PTM from photos and their light directions (.lp), streamed band by band so memory
// stays at the output PTM plus two bands of each photo (see docs/fitting.md).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <atomic>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>

#include "cli.hpp"
#include "image_load.hpp"
#include "image_save.hpp"
#include "inputs.hpp"
#include "ptm/error.hpp"
#include "ptm/fit.hpp"
#include "ptm/format.hpp"
#include "ptm/lights.hpp"

namespace ptmkit {
namespace {

constexpr int kDecodeRows = 16;  // rows decoded per photo and step (two such bands in flight)

struct Photos {
    std::vector<std::string> paths;
    std::vector<ptm::Vec3> lights;
};

// The photos and lights: the .lp's own names, or (with a folder) the folder's photos in natural
// order paired with the .lp's lights in order.
Photos gatherPhotos(const Args& a) {
    std::string lp = a.get("lp", "");
    const auto& pos = a.positionals();
    if (pos.size() > 1) throw UsageError("fit: expected at most one folder of photos");
    if (lp.empty()) {
        if (pos.empty()) throw UsageError("fit: missing --lp (or a folder holding exactly one .lp file)");
        std::vector<std::string> found;
        for (const auto& e : std::filesystem::directory_iterator(pos[0]))
            if (e.path().extension() == ".lp") found.push_back(e.path().string());
        if (found.size() != 1)
            throw UsageError("fit: " + pos[0] + " holds " + std::to_string(found.size()) + " .lp files; name one with --lp");
        lp = found[0];
    }
    Photos p;
    const auto entries = ptm::readLp(lp, pos.empty());
    for (const auto& e : entries) p.lights.push_back(e.direction), p.paths.push_back(e.path);
    // Degenerate light sets are reported against the .lp file, before any photo is opened.
    try {
        ptm::checkLights(p.lights);
    } catch (const ptm::Error& e) {
        throw ptm::Error(e.reason(), lp, "lights");
    }
    if (!pos.empty()) {
        p.paths = listPhotos(pos[0]);
        if (p.paths.size() != entries.size())
            throw ptm::Error(pos[0] + " holds " + std::to_string(p.paths.size()) + " photos but " + lp + " has " +
                             std::to_string(entries.size()) + " lights");
    }
    return p;
}

// All photos open at once, decoded a band at a time (parallel over photos).
class Stack {
public:
    explicit Stack(const std::vector<std::string>& paths) {
        for (const auto& p : paths) readers_.push_back(openImage(p));
        const auto& r0 = *readers_[0];
        for (const auto& r : readers_)
            if (r->width() != r0.width() || r->height() != r0.height() || r->channels() != r0.channels() ||
                r->type() != r0.type())
                throw ptm::Error(std::to_string(r->width()) + "x" + std::to_string(r->height()) + ", " +
                                     std::to_string(r->channels()) + " channels: differs from " + r0.path() + " (" +
                                     std::to_string(r0.width()) + "x" + std::to_string(r0.height()) + ", " +
                                     std::to_string(r0.channels()) + " channels, same sample depth required)",
                                 r->path());
    }
    int width() const { return readers_[0]->width(); }
    int height() const { return readers_[0]->height(); }
    std::size_t size() const { return readers_.size(); }
    ImageReader& reader(std::size_t i) { return *readers_[i]; }

    // Buffers for `rows` rows of every photo.
    struct Band {
        std::vector<std::vector<std::uint8_t>> data;
        std::vector<ptm::ImageView> views;
    };
    Band makeBand() const {
        Band b;
        for (const auto& r : readers_) b.data.emplace_back(r->rowBytes() * kDecodeRows);
        return b;
    }
    // Decodes the next `rows` rows of photo i into band b.
    void decode(Band& b, std::size_t i, int rows) {
        auto& r = *readers_[i];
        r.readRows(b.data[i].data(), rows);
        if (b.views.size() != readers_.size()) b.views.resize(readers_.size());
        b.views[i] = ptm::ImageView::packed(b.data[i].data(), r.width(), rows, r.channels(), r.type());
    }

private:
    std::vector<std::unique_ptr<ImageReader>> readers_;
};

// Runs task(i) for i in [0, n) on `threads` threads (0 = all cores); rethrows the first error.
template <typename Task>
void runTasks(int n, int threads, Task&& task) {
    const int t = std::max(1, std::min(n, threads > 0 ? threads : int(std::thread::hardware_concurrency())));
    std::atomic<int> next{0};
    std::exception_ptr error;
    std::mutex m;
    auto work = [&] {
        for (int i; (i = next.fetch_add(1)) < n;) {
            try {
                task(i);
            } catch (...) {
                std::lock_guard<std::mutex> lock(m);
                if (!error) error = std::current_exception();
                next = n;
            }
        }
    };
    std::vector<std::thread> pool;
    for (int k = 1; k < t; ++k) pool.emplace_back(work);
    work();
    for (auto& th : pool) th.join();
    if (error) std::rethrow_exception(error);
}

// Runs over all bands: decoding band k+1 (one task per photo) overlaps consuming band k.
template <typename Consume>
void streamBands(Stack& stack, int threads, Progress* progress, Consume&& consume) {
    Stack::Band bands[2] = {stack.makeBand(), stack.makeBand()};
    const int h = stack.height(), n = int(stack.size());
    auto rowsAt = [&](int y) { return std::min(kDecodeRows, h - y); };
    runTasks(n, threads, [&](int i) { stack.decode(bands[0], std::size_t(i), rowsAt(0)); });
    for (int y = 0, k = 0; y < h; y += kDecodeRows, ++k) {
        const int next = y + kDecodeRows;
        Stack::Band& cur = bands[k % 2];
        Stack::Band& nxt = bands[(k + 1) % 2];
        // Task 0 consumes the current band (single-threaded inside), tasks 1..n decode the next.
        runTasks(n + 1, threads, [&](int i) {
            if (i == 0) consume(cur.views, y);  // first, so it overlaps the decoding
            else if (next < h) stack.decode(nxt, std::size_t(i - 1), rowsAt(next));
        });
        if (progress) progress->update(double(std::min(h, next)) / h);
    }
}

ptm::Rect parseRect(const std::string& text) {
    const auto v = parseNumberList(text, "--white-patch");
    if (v.size() != 4 || v[2] < 1 || v[3] < 1)
        throw UsageError("--white-patch: expected x,y,width,height in pixels, got '" + text + "'");
    return {int(v[0]), int(v[1]), int(v[2]), int(v[3])};
}

int runFit(const Args& a) {
    const std::string out = a.require("output");
    const std::string format = a.get("format", "lrgb");
    if (format != "lrgb" && format != "rgb") throw UsageError("--format: expected lrgb or rgb, got '" + format + "'");
    ptm::FitOptions opt;
    opt.kind = format == "rgb" ? ptm::Kind::Rgb : ptm::Kind::Lrgb;
    const int trim = a.getInt("trim", 0);
    opt.trimDark = a.getInt("trim-dark", trim);
    opt.trimBright = a.getInt("trim-bright", trim);
    opt.linearize = a.has("linear");
    ptm::WriteOptions wopt;
    if (a.has("jpeg")) {
        if (opt.kind != ptm::Kind::Lrgb) throw UsageError("--jpeg writes PTM_FORMAT_JPEG_LRGB: use it with --format lrgb");
        wopt.format = ptm::FileFormat::JpegLrgb;
        wopt.jpegQuality = a.getInt("jpeg", 95);
        if (wopt.jpegQuality < 1 || wopt.jpegQuality > 100) throw UsageError("--jpeg: quality must be 1..100");
    }
    const bool loo = a.has("leave-one-out"), report = a.has("report") || loo;
    const auto errorImage = a.get("error-image");
    checkOutputFolder(out);
    if (errorImage) {
        imageTypeFor(*errorImage);
        checkOutputFolder(*errorImage);
    }
    // Everything is checked before decoding: lights, files, sizes.
    const Photos photos = gatherPhotos(a);
    opt.exec.threads = 1;  // the fit runs beside the decoders, which use the threads
    std::unique_ptr<Stack> stack = std::make_unique<Stack>(photos.paths);
    const int w = stack->width(), h = stack->height(), n = int(photos.paths.size());
    if (auto patch = a.get("white-patch")) {
        const ptm::Rect r = parseRect(*patch);
        std::vector<double> means;
        for (const auto& p : photos.paths) {
            auto rd = openImage(p);
            if (r.x < 0 || r.y < 0 || r.x + r.width > w || r.y + r.height > h)
                throw UsageError("--white-patch lies outside the " + std::to_string(w) + "x" + std::to_string(h) + " photos");
            std::vector<std::uint8_t> rows(rd->rowBytes() * std::size_t(r.y + r.height));
            rd->readRows(rows.data(), r.y + r.height);  // only down to the patch
            means.push_back(ptm::regionMean(
                ptm::ImageView::packed(rows.data(), w, r.y + r.height, rd->channels(), rd->type()), r, opt.linearize));
        }
        opt.gains = ptm::gainsFromMeans(means, photos.lights);
    }
    ptm::Fitter fitter(w, h, photos.lights, opt);
    ptm::Ptm ptm;
    {
        Progress progress("fitting " + std::to_string(n) + " photos", a.quiet());
        streamBands(*stack, a.threads(), &progress, [&](const std::vector<ptm::ImageView>& views, int y) {
            fitter.addAll(views, y);
        });
        ptm = fitter.finish();
    }
    stack.reset();
    ptm::writePtm(out, ptm, wopt);
    if (!a.quiet())
        std::fprintf(stderr, "fit: %d photos %dx%d -> %s (%s, %s samples)\n", n, w, h, out.c_str(),
                     format == "rgb" ? "RGB" : "LRGB", ptm.attributes["ptm:colorspace"].c_str());
    if (!report && !errorImage) return 0;

    // Second pass: the file as written (encoded and decoded by our reader, as any viewer reads
    // it) relit at each light against its photo, beside the float model it was written from.
    const ptm::Ptm written = ptm::decodePtm(ptm::encodePtm(ptm, wopt));
    ptm::FitEvaluator fileEvaluator(written, photos.lights, opt, loo, bool(errorImage));
    ptm::FitEvaluator modelEvaluator(ptm, photos.lights, opt, loo, false);
    Stack again(photos.paths);
    {
        Progress progress("evaluating", a.quiet());
        streamBands(again, a.threads(), &progress, [&](const std::vector<ptm::ImageView>& views, int y) {
            for (int i = 0; i < n; ++i) {
                fileEvaluator.add(i, views[std::size_t(i)], y);
                if (report) modelEvaluator.add(i, views[std::size_t(i)], y);
            }
        });
    }
    const ptm::FitReport r = fileEvaluator.report();
    if (report) {
        const ptm::FitReport m = modelEvaluator.report();
        std::printf("%-40s %12s %12s%s\n", "photo", "file/255", "model/255",
                    loo ? "  leave-one-out file/255  model/255" : "");
        const auto row = [&](const std::string& name, double file, double model, double looFile, double looModel) {
            std::printf("%-40s %12.3f %12.3f", name.c_str(), file * 255, model * 255);
            if (loo) std::printf("  %22.3f %10.3f", looFile * 255, looModel * 255);
            std::printf("\n");
        };
        for (int i = 0; i < n; ++i) {
            const std::size_t k = std::size_t(i);
            row(std::filesystem::path(photos.paths[k]).filename().string(), r.imageRmse[k], m.imageRmse[k],
                loo ? r.leaveOneOutRmse[k] : 0.0, loo ? m.leaveOneOutRmse[k] : 0.0);
        }
        row("all", r.rmse, m.rmse, r.leaveOneOutTotal, m.leaveOneOutTotal);
    }
    if (errorImage) {
        FloatImage e;
        e.width = w, e.height = h, e.channels = 1;
        e.pixels = r.errorImage;
        e.channelNames = {"Y"};
        writeImage(*errorImage, e, 8);
    }
    return 0;
}

Command makeFitCommand() {
    Command c;
    c.name = "fit";
    c.summary = "fit a PTM to photos taken under known lights";
    c.usage =
        "ptmkit fit --lp lights.lp [options] -o out.ptm\n"
        "       ptmkit fit DIR [--lp lights.lp] [options] -o out.ptm\n\n"
        "With --lp only, the .lp names the photos (relative to its folder). With a folder DIR, its photos\n"
        "(natural order, files named *mask* left out) are paired in order with the .lp's lights, e.g.\n"
        "lights found on a chrome sphere applied to the object shot under the same lights.\n"
        "Photos: JPEG (EXIF orientation applied), PNG and TIFF 8/16-bit, PGM/PPM; others via OpenImageIO.\n"
        "--report prints the RMSE of the file as written, relit at each light, against its photo (in 8-bit\n"
        "levels), beside the float model's; --leave-one-out adds the error of each photo predicted by a fit\n"
        "without it. --error-image shows the file's error.";
    c.options = {
        {"lp", true, "light file: N, then 'name x y z' lines", "FILE"},
        {"output", true, "output .ptm", "FILE", 'o'},
        {"format", true, "lrgb (default) or rgb", "KIND"},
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
