// The streaming least-squares fitter (see fit.hpp and docs/fitting.md).
#include <algorithm>
#include <atomic>
#include <cstring>
#include <memory>
#include <numeric>
#include <optional>
#include <string>

#include "fit/fit_detail.hpp"
#include "parallel/parallel.hpp"
#include "ptm/error.hpp"

namespace ptm {
namespace {

// 8 floats: the accumulators of the hot loop live in registers as these (GCC/Clang vector
// extension; compiles to AVX/SSE/NEON or scalar code as the target allows).
typedef float v8 __attribute__((vector_size(32)));
constexpr int kBlock = 64;           // pixels per block of the all-images kernel (multiple of 8)
constexpr int kBandPixels = 16384;   // pixels per band of the streaming accumulators

v8 load8(const float* p) {
    v8 v;
    std::memcpy(&v, p, sizeof v);
    return v;
}

}  // namespace

struct Fitter::Impl {
    int width = 0, height = 0, n = 0;
    FitOptions opt;
    std::vector<Vec3> lights;
    detail::Design design;
    std::vector<float> weights;  // 6 × N: pinv · gain, k-major (weights[k*N + i])
    std::array<std::optional<detail::SampleConverter>, 3> converters;
    Ptm out;
    int bandRows = 1;
    int channels = 0;                 // fixed by the first image added
    std::vector<std::uint8_t> seen;   // N × height: row y of image i was added
    struct Band {
        std::vector<float> acc;  // (channels·6) planes of bandRows·width floats
        std::int64_t rowsDone = 0;
    };
    std::vector<std::unique_ptr<Band>> bands;
    std::vector<std::array<double, 21>> outer;  // per image: packed AᵢᵀAᵢ (trimmed fits)
    std::atomic<std::int64_t> trimFallbacks{0};
    bool finished = false;

    bool trimmed() const { return opt.trimDark + opt.trimBright > 0; }

    const detail::SampleConverter& converter(SampleType t) {
        auto& c = converters[std::size_t(t)];
        if (!c) c.emplace(t, opt.linearize);
        return *c;
    }

    void checkChannels(const ImageView& v, int index) {
        if (channels == 0) channels = v.channels;
        if (v.channels != channels)
            throw Error("image " + std::to_string(index) + " has " + std::to_string(v.channels) +
                        " channels, the first image had " + std::to_string(channels));
    }

    void markRows(int index, int y0, int rows) {
        for (int y = y0; y < y0 + rows; ++y) {
            auto& s = seen[std::size_t(index) * height + y];
            if (s) throw Error("image " + std::to_string(index) + ": row " + std::to_string(y) + " added twice");
            s = 1;
        }
    }

    // Writes the coefficients of pixel (x, y) from its per-channel fit f (gray: f[0] only).
    void writePixel(float f[3][6], const float* r, int x, int y) {
        if (channels == 1)
            for (int k = 0; k < 6; ++k) f[1][k] = f[2][k] = f[0][k];
        const std::size_t p = std::size_t(y) * width + x;
        const std::size_t plane = out.pixelCount();
        float* o = out.data().data() + p;
        if (opt.kind == Kind::Rgb) {
            for (int c = 0; c < 3; ++c)
                for (int k = 0; k < 6; ++k) o[plane * std::size_t(rgbCoeffPlane(c, k))] = f[c][k];
            return;
        }
        float meanRow[6];
        for (int k = 0; k < 6; ++k) meanRow[k] = float(design.meanRow[k]);
        float l[9];
        detail::lrgbPixel(r, meanRow, f, l);
        for (int q = 0; q < 9; ++q) o[plane * std::size_t(q)] = l[q];
    }

    // Untrimmed block: F[c][k] = Σ_i w[k][i]·s[i][c] with the 6 sums of 8 pixels in registers,
    // then the 8 pixels are solved together (lrgbSolve on vectors) and stored.
    void solveBlock(const float* scratch, int count, float scale, int x0, int y) {
        const int nc = channels;
        float meanRow[6];
        for (int k = 0; k < 6; ++k) meanRow[k] = float(design.meanRow[k]);
        for (int p0 = 0; p0 < count; p0 += 8) {
            v8 f[3][6];
            for (int c = 0; c < nc; ++c) {
                v8 acc[6] = {};
                for (int i = 0; i < n; ++i) {
                    const v8 s = load8(scratch + (std::size_t(i) * nc + c) * kBlock + p0);
                    for (int k = 0; k < 6; ++k) acc[k] += weights[std::size_t(k) * n + i] * s;
                }
                for (int k = 0; k < 6; ++k) f[c][k] = acc[k] * scale;
            }
            if (nc == 1)
                for (int k = 0; k < 6; ++k) f[1][k] = f[2][k] = f[0][k];
            const std::size_t lanes = std::size_t(std::min(8, count - p0)) * sizeof(float);
            float* o = out.data().data() + std::size_t(y) * width + x0 + p0;
            const std::size_t plane = out.pixelCount();
            if (opt.kind == Kind::Rgb) {
                for (int c = 0; c < 3; ++c)
                    for (int k = 0; k < 6; ++k) std::memcpy(o + plane * std::size_t(rgbCoeffPlane(c, k)), &f[c][k], lanes);
            } else {
                v8 l[9];
                detail::lrgbSolve<v8>(design.cholesky.data(), meanRow, f, l);
                for (int q = 0; q < 9; ++q) std::memcpy(o + plane * std::size_t(q), &l[q], lanes);
            }
        }
    }

    // Trimmed pixel: drop the darkest/brightest samples, weighted least squares (6×6 solve).
    void solveTrimmed(const float* scratch, int count, float scale, int x0, int y) {
        const int nc = channels;
        std::vector<float> lum(static_cast<std::size_t>(n));
        std::vector<int> order(static_cast<std::size_t>(n));
        for (int p = 0; p < count; ++p) {
            for (int i = 0; i < n; ++i) {
                float s = 0;
                for (int c = 0; c < nc; ++c) s += scratch[(std::size_t(i) * nc + c) * kBlock + p];
                lum[std::size_t(i)] = s * opt.gains[std::size_t(i)];
            }
            std::iota(order.begin(), order.end(), 0);
            // Ties broken by index so the choice is deterministic.
            std::sort(order.begin(), order.end(), [&](int a, int b) {
                return lum[std::size_t(a)] < lum[std::size_t(b)] || (lum[std::size_t(a)] == lum[std::size_t(b)] && a < b);
            });
            double g[36] = {};
            double b[3][6] = {};
            for (int j = opt.trimDark; j < n - opt.trimBright; ++j) {
                const int i = order[std::size_t(j)];
                const auto& o = outer[std::size_t(i)];
                for (int r = 0, q = 0; r < 6; ++r)
                    for (int c = r; c < 6; ++c, ++q) g[r * 6 + c] += o[std::size_t(q)];
                const auto& row = design.rows[std::size_t(i)];
                for (int c = 0; c < nc; ++c) {
                    const double s = double(scratch[(std::size_t(i) * nc + c) * kBlock + p]) * scale * opt.gains[std::size_t(i)];
                    for (int k = 0; k < 6; ++k) b[c][k] += row[k] * s;
                }
            }
            for (int r = 0; r < 6; ++r)
                for (int c = 0; c < r; ++c) g[r * 6 + c] = g[c * 6 + r];
            float rr[21];
            float f[3][6];
            if (!detail::cholesky6(g, rr, 1e-7)) {
                // The kept subset cannot determine a biquadratic: this pixel uses all samples.
                trimFallbacks.fetch_add(1, std::memory_order_relaxed);
                std::memcpy(rr, design.cholesky.data(), sizeof rr);
                for (int c = 0; c < nc; ++c)
                    for (int k = 0; k < 6; ++k) {
                        double s = 0;
                        for (int i = 0; i < n; ++i)
                            s += double(weights[std::size_t(k) * n + i]) * scratch[(std::size_t(i) * nc + c) * kBlock + p];
                        f[c][k] = float(s * scale);
                    }
            } else {
                for (int c = 0; c < nc; ++c) {
                    // Solve RᵀR f = b: forward then back substitution.
                    double z[6];
                    for (int i = 0; i < 6; ++i) {
                        double s = b[c][i];
                        for (int j = 0; j < i; ++j) s -= double(rr[detail::packedIndex(j, i)]) * z[j];
                        z[i] = s / rr[detail::packedIndex(i, i)];
                    }
                    for (int i = 5; i >= 0; --i) {
                        double s = z[i];
                        for (int j = i + 1; j < 6; ++j) s -= double(rr[detail::packedIndex(i, j)]) * f[c][j];
                        f[c][i] = float(s / rr[detail::packedIndex(i, i)]);
                    }
                }
            }
            writePixel(f, rr, x0 + p, y);
        }
    }

    void addAll(std::span<const ImageView> views, int y0) {
        if (int(views.size()) != n)
            throw Error("addAll got " + std::to_string(views.size()) + " images for " + std::to_string(n) + " lights");
        const int rows = views.empty() ? 0 : views[0].height;
        if (y0 < 0 || y0 + rows > height)
            throw Error("rows " + std::to_string(y0) + ".." + std::to_string(y0 + rows) + " outside the " +
                        std::to_string(height) + "-row image");
        for (int i = 0; i < n; ++i) {
            detail::checkView(views[std::size_t(i)], width, rows, "image " + std::to_string(i));
            checkChannels(views[std::size_t(i)], i);
            if (views[std::size_t(i)].type != views[0].type)
                throw Error("image " + std::to_string(i) + " has another sample type than image 0");
        }
        for (int i = 0; i < n; ++i) markRows(i, y0, rows);
        const auto& conv = converter(views[0].type);
        const bool raw = !conv.usesLut() && views[0].type != SampleType::F32;
        const float scale = raw ? conv.rawScale() : 1.0f;
        const int nc = channels;
        detail::parallelFor(rows, std::max(1, 4096 / width), opt.exec, [&](std::int64_t r0, std::int64_t r1) {
            std::vector<float> scratch(std::size_t(n) * nc * kBlock);
            for (std::int64_t r = r0; r < r1; ++r)
                for (int x0 = 0; x0 < width; x0 += kBlock) {
                    const int count = std::min(kBlock, width - x0);
                    for (int i = 0; i < n; ++i) {
                        float* dst[3];
                        for (int c = 0; c < nc; ++c) dst[c] = scratch.data() + (std::size_t(i) * nc + c) * kBlock;
                        conv.load(views[std::size_t(i)], int(r), x0, count, dst, !raw);
                        // Pad the block so the 8-wide loads never read stale values.
                        for (int c = 0; c < nc; ++c) std::fill(dst[c] + count, dst[c] + kBlock, 0.0f);
                    }
                    if (trimmed()) solveTrimmed(scratch.data(), count, scale, x0, y0 + int(r));
                    else solveBlock(scratch.data(), count, scale, x0, y0 + int(r));
                }
        });
    }

    void add(int index, const ImageView& v, int y0) {
        if (trimmed())
            throw Error("a trimmed fit needs all samples of a pixel at once: use Fitter::addAll");
        if (index < 0 || index >= n)
            throw Error("image index " + std::to_string(index) + " outside 0.." + std::to_string(n - 1));
        const std::string what = "image " + std::to_string(index);
        if (y0 < 0 || y0 + v.height > height)
            throw Error(what + ": rows " + std::to_string(y0) + ".." + std::to_string(y0 + v.height) +
                        " outside the " + std::to_string(height) + "-row image");
        detail::checkView(v, width, v.height, what);
        checkChannels(v, index);
        markRows(index, y0, v.height);
        const int nc = channels;
        const std::size_t bandPixels = std::size_t(bandRows) * width;
        const int b0 = y0 / bandRows, b1 = (y0 + v.height - 1) / bandRows;
        for (int b = b0; b <= b1 && v.height > 0; ++b) {
            auto& band = bands[std::size_t(b)];
            if (!band) {
                band = std::make_unique<Band>();
                band->acc.assign(bandPixels * 6 * nc, 0.0f);
            }
        }
        const auto& conv = converter(v.type);
        const bool raw = !conv.usesLut() && v.type != SampleType::F32;
        float w[6];
        for (int k = 0; k < 6; ++k) w[k] = weights[std::size_t(k) * n + index] * (raw ? conv.rawScale() : 1.0f);
        detail::parallelFor(v.height, std::max(1, 4096 / width), opt.exec, [&](std::int64_t r0, std::int64_t r1) {
            std::vector<float> s(std::size_t(nc) * kBlock);
            for (std::int64_t r = r0; r < r1; ++r) {
                const int y = y0 + int(r);
                Band& band = *bands[std::size_t(y / bandRows)];
                const std::size_t rowOff = std::size_t(y % bandRows) * width;
                for (int x0 = 0; x0 < width; x0 += kBlock) {
                    const int count = std::min(kBlock, width - x0);
                    float* dst[3] = {s.data(), s.data() + kBlock, s.data() + 2 * kBlock};
                    conv.load(v, int(r), x0, count, dst, !raw);
                    for (int c = 0; c < nc; ++c)
                        for (int k = 0; k < 6; ++k) {
                            float* a = band.acc.data() + std::size_t(c * 6 + k) * bandPixels + rowOff + x0;
                            const float wk = w[k];
                            const float* sc = dst[c];
                            for (int x = 0; x < count; ++x) a[x] += wk * sc[x];
                        }
                }
            }
        });
        for (int b = b0; b <= b1 && v.height > 0; ++b) {
            Band& band = *bands[std::size_t(b)];
            const int bandStart = b * bandRows, bandEnd = std::min(height, bandStart + bandRows);
            band.rowsDone += std::min(bandEnd, y0 + v.height) - std::max(bandStart, y0);
            if (band.rowsDone == std::int64_t(n) * (bandEnd - bandStart)) finishBand(b);
        }
    }

    void finishBand(int b) {
        Band& band = *bands[std::size_t(b)];
        const std::size_t bandPixels = std::size_t(bandRows) * width;
        const int bandStart = b * bandRows, bandEnd = std::min(height, bandStart + bandRows);
        detail::parallelFor(bandEnd - bandStart, std::max(1, 4096 / width), opt.exec, [&](std::int64_t r0, std::int64_t r1) {
            for (std::int64_t r = r0; r < r1; ++r)
                for (int x = 0; x < width; ++x) {
                    float f[3][6];
                    for (int c = 0; c < channels; ++c)
                        for (int k = 0; k < 6; ++k)
                            f[c][k] = band.acc[std::size_t(c * 6 + k) * bandPixels + std::size_t(r) * width + x];
                    writePixel(f, design.cholesky.data(), x, bandStart + int(r));
                }
        });
        bands[std::size_t(b)].reset();  // frees the accumulators
    }
};

Fitter::Fitter(int width, int height, std::span<const Vec3> lights, FitOptions options) : impl_(nullptr) {
    if (width < 1 || height < 1 || width > Ptm::kMaxDimension || height > Ptm::kMaxDimension)
        throw Error("image size " + std::to_string(width) + "x" + std::to_string(height) + " is not in 1.." +
                    std::to_string(Ptm::kMaxDimension));
    auto impl = std::make_unique<Impl>();
    impl->lights = checkLights(lights);
    impl->n = int(lights.size());
    const int n = impl->n;
    if (options.trimDark < 0 || options.trimBright < 0 || n - options.trimDark - options.trimBright < 6)
        throw Error("trimming " + std::to_string(options.trimDark) + " dark and " + std::to_string(options.trimBright) +
                        " bright samples of " + std::to_string(n) + " leaves fewer than 6",
                    {}, "trim");
    if (options.gains.empty()) options.gains.assign(std::size_t(n), 1.0f);
    if (int(options.gains.size()) != n)
        throw Error(std::to_string(options.gains.size()) + " gains for " + std::to_string(n) + " images", {}, "gains");
    for (float g : options.gains)
        if (!(g > 0) || !std::isfinite(g)) throw Error("gains must be positive and finite", {}, "gains");
    impl->width = width;
    impl->height = height;
    impl->opt = std::move(options);
    impl->design = detail::makeDesign(impl->lights);
    impl->weights.resize(std::size_t(6) * n);
    for (int k = 0; k < 6; ++k)
        for (int i = 0; i < n; ++i)
            impl->weights[std::size_t(k) * n + i] =
                float(impl->design.pinv[std::size_t(k) * n + i] * impl->opt.gains[std::size_t(i)]);
    for (int i = 0; i < n; ++i) {
        std::array<double, 21> o{};
        const auto& r = impl->design.rows[std::size_t(i)];
        for (int a = 0, q = 0; a < 6; ++a)
            for (int b = a; b < 6; ++b, ++q) o[std::size_t(q)] = r[a] * r[b];
        impl->outer.push_back(o);
    }
    impl->bandRows = std::max(1, std::min(height, kBandPixels / width));
    impl->bands.resize(std::size_t((height + impl->bandRows - 1) / impl->bandRows));
    impl->seen.assign(std::size_t(n) * height, 0);
    impl->out = Ptm(width, height, impl->opt.kind);
    impl_ = impl.release();
}

Fitter::~Fitter() { delete impl_; }
Fitter::Fitter(Fitter&& o) noexcept : impl_(o.impl_) { o.impl_ = nullptr; }
Fitter& Fitter::operator=(Fitter&& o) noexcept {
    std::swap(impl_, o.impl_);
    return *this;
}

int Fitter::bandRows() const noexcept { return impl_->bandRows; }
int Fitter::width() const noexcept { return impl_->width; }
int Fitter::height() const noexcept { return impl_->height; }
int Fitter::lightCount() const noexcept { return impl_->n; }

void Fitter::add(int index, const ImageView& rows, int y0) {
    if (!impl_ || impl_->finished) throw Error("Fitter::add after finish()");
    impl_->add(index, rows, y0);
}

void Fitter::addAll(std::span<const ImageView> views, int y0) {
    if (!impl_ || impl_->finished) throw Error("Fitter::addAll after finish()");
    impl_->addAll(views, y0);
}

Ptm Fitter::finish() {
    if (!impl_ || impl_->finished) throw Error("Fitter::finish called twice");
    auto& im = *impl_;
    for (int i = 0; i < im.n; ++i)
        for (int y = 0; y < im.height; ++y)
            if (!im.seen[std::size_t(i) * im.height + y])
                throw Error("image " + std::to_string(i) + ": row " + std::to_string(y) + " was never added");
    im.finished = true;
    Ptm out = std::move(im.out);
    out.file.format = im.opt.kind == Kind::Lrgb ? FileFormat::Lrgb : FileFormat::Rgb;
    out.attributes["ptm:colorspace"] = im.opt.linearize ? "linear" : "sRGB";
    out.attributes["ptm:fitter"] = std::string("ptmkit ") + (im.opt.kind == Kind::Lrgb ? "LRGB" : "RGB") +
                                   " least squares" +
                                   (im.trimmed() ? ", trimmed " + std::to_string(im.opt.trimDark) + " dark / " +
                                                       std::to_string(im.opt.trimBright) + " bright"
                                                 : std::string());
    out.attributes["ptm:lights"] = std::to_string(im.n);
    if (im.trimmed()) out.attributes["ptm:trim_fallback_pixels"] = std::to_string(im.trimFallbacks.load());
    return out;
}

Ptm fitPtm(std::span<const ImageView> images, std::span<const Vec3> lights, const FitOptions& options) {
    if (images.size() != lights.size())
        throw Error(std::to_string(images.size()) + " images for " + std::to_string(lights.size()) + " lights");
    if (images.empty()) throw Error("no images to fit");
    Fitter f(images[0].width, images[0].height, lights, options);
    f.addAll(images, 0);
    return f.finish();
}

}  // namespace ptm
