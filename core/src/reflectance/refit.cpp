// SPDX-License-Identifier: Apache-2.0
// Refits (ptm/reflectance.hpp): a reflectance sampled under even lights and fitted as another kind.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "parallel/parallel.hpp"
#include "ptm/error.hpp"
#include "ptm/fit.hpp"
#include "ptm/hsh_fit.hpp"
#include "ptm/reflectance.hpp"

namespace ptm {

std::vector<Vec3> refitLights(int count) {
    if (count < 1) throw Error("refit: the light count must be at least 1", {}, "lights");
    std::vector<Vec3> lights;
    const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
    for (int k = 0; k < count; ++k) {
        const double r = 0.98 * std::sqrt((k + 0.5) / count), a = golden * k;
        lights.push_back({float(r * std::cos(a)), float(r * std::sin(a)), float(std::sqrt(1.0 - r * r))});
    }
    return lights;
}

namespace {

// exec.progress gets `fraction`; a false answer cancels.
void report(const Exec& exec, double fraction) {
    if (exec.progress && !exec.progress(fraction)) throw Cancelled();
}

// Hands addAll(views, y0) the source's samples under every light, at most `maxBand` rows (and
// about 64 MB of samples) at a time. Sampling is the costly part (lights × pixels), so the
// lights are spread over the threads; each light's samples are computed alone, so the result
// does not depend on the thread count.
template <typename AddAll>
void streamSamples(const Reflectance& source, const std::vector<Vec3>& lights, int maxBand, const Exec& exec,
                   AddAll&& addAll) {
    const std::size_t perRow = lights.size() * std::size_t(source.width()) * 3;
    const int band = int(std::clamp<std::size_t>((std::size_t(16) << 20) / perRow, 1, std::size_t(maxBand)));
    const std::size_t bandValues = std::size_t(band) * std::size_t(source.width()) * 3;
    std::vector<std::vector<float>> samples(lights.size(), std::vector<float>(bandValues));
    std::vector<ImageView> views(lights.size());
    const Exec threadsOnly{exec.threads, {}};
    for (int y0 = 0; y0 < source.height(); y0 += band) {
        const int y1 = std::min(source.height(), y0 + band);
        detail::parallelFor(std::int64_t(lights.size()), 1, threadsOnly, [&](std::int64_t l0, std::int64_t l1) {
            for (std::int64_t l = l0; l < l1; ++l) source.sample(lights[l], y0, y1, samples[l].data());
        });
        for (std::size_t l = 0; l < lights.size(); ++l)
            views[l] = ImageView::packed(samples[l].data(), source.width(), y1 - y0, 3, SampleType::F32);
        addAll(views, y0);
        report(exec, double(y1) / source.height());
    }
}

// A fitter of `Options` fed with the source's samples under refitLights(lightCount): the setup
// fitPtmTo and fitHshTo share. `configure` sets the options particular to the fit.
template <typename Fitter, typename Options, typename Configure>
Fitter fedFitter(const Reflectance& source, int lightCount, const Exec& exec, Configure&& configure) {
    const std::vector<Vec3> lights = refitLights(lightCount);
    Options options;
    configure(options);
    options.exec.threads = exec.threads;
    Fitter fitter(source.width(), source.height(), lights, options);
    int band = 64;  // rows per batch of samples; a PTM fitter says which bands it accumulates
    if constexpr (requires { fitter.bandRows(); }) band = fitter.bandRows();
    streamSamples(source, lights, band, exec,
                  [&](const std::vector<ImageView>& views, int y0) { fitter.addAll(views, y0); });
    return fitter;
}

}  // namespace

Ptm fitPtmTo(const Reflectance& source, Kind kind, int lightCount, const Exec& exec) {
    return fedFitter<Fitter, FitOptions>(source, lightCount, exec, [&](FitOptions& o) { o.kind = kind; }).finish();
}

std::vector<std::uint8_t> fitHshTo(const Reflectance& source, int order, int lightCount, const Exec& exec) {
    return fedFitter<HshFitter, HshFitOptions>(source, lightCount, exec, [&](HshFitOptions& o) { o.order = order; })
        .finishFile()
        .bytes;
}

double refitRmsError(const Reflectance& source, const Reflectance& fit, int lightCount, const Exec& exec) {
    if (source.width() != fit.width() || source.height() != fit.height())
        throw Error("refitRmsError: the fit is " + std::to_string(fit.width()) + "x" + std::to_string(fit.height()) +
                        ", the source " + std::to_string(source.width()) + "x" + std::to_string(source.height()),
                    {}, "size");
    const std::vector<Vec3> lights = refitLights(lightCount);
    // Sums per chunk of rows, added in chunk order: the same total at every thread count.
    const std::int64_t grain = std::max<std::int64_t>(1, 16384 / source.width());
    std::vector<double> sums(std::size_t(detail::chunkCount(source.height(), grain)), 0.0);
    detail::parallelFor(source.height(), grain, exec, [&](std::int64_t y0, std::int64_t y1) {
        const std::size_t n = std::size_t(y1 - y0) * std::size_t(source.width()) * 3;
        std::vector<float> a(n), b(n);
        double sum = 0;
        for (const Vec3& l : lights) {
            source.sample(l, int(y0), int(y1), a.data());
            fit.sample(l, int(y0), int(y1), b.data());
            for (std::size_t k = 0; k < n; ++k) sum += double(a[k] - b[k]) * double(a[k] - b[k]);
        }
        sums[std::size_t(y0 / grain)] = sum;
    });
    double total = 0;
    for (const double s : sums) total += s;
    const double values = double(source.width()) * double(source.height()) * 3 * double(lights.size());
    return 255.0 * std::sqrt(total / values);
}

}  // namespace ptm
