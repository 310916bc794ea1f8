// SPDX-License-Identifier: Apache-2.0
#include "reflectance.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

#include "inputs.hpp"
#include "ptm/error.hpp"
#include "ptm/fit.hpp"
#include "ptm/hsh_fit.hpp"

namespace ptmkit {

ptm::Reflectance loadReflectance(const std::string& path, const Args& args) {
    if (inputTypeFor(path) == InputType::Rti) return ptm::Reflectance(ptm::readRti(path), path);
    if (inputTypeFor(path) == InputType::Web) return ptm::Reflectance(ptm::readWebRti(path, makeExec(args)), path);
    return ptm::Reflectance(loadPtm(path, args), path);
}

namespace {

// Sunflower spiral: evenly spread over the disk |(lu, lv)| <= 0.98 (the rim itself would be
// grazing light), so every region of the light hemisphere weighs the same.
std::vector<ptm::Vec3> diskLights(int lightCount) {
    std::vector<ptm::Vec3> lights;
    const double golden = M_PI * (3.0 - std::sqrt(5.0));
    for (int k = 0; k < lightCount; ++k) {
        const double r = 0.98 * std::sqrt((k + 0.5) / lightCount), a = golden * k;
        const double x = r * std::cos(a), y = r * std::sin(a);
        lights.push_back({float(x), float(y), float(std::sqrt(1.0 - r * r))});
    }
    return lights;
}

// Hands addAll(views, y0) the source's samples under every light, at most `maxBand` rows (and
// ~64 MB of samples) at a time.
template <typename AddAll>
void streamSamples(const ptm::Reflectance& source, const std::vector<ptm::Vec3>& lights, int maxBand, const Args& args,
                   Progress& progress, AddAll&& addAll) {
    const std::size_t perRow = lights.size() * std::size_t(source.width()) * 3;
    const int band = int(std::clamp<std::size_t>((std::size_t(16) << 20) / perRow, 1, std::size_t(maxBand)));
    const std::size_t bandValues = std::size_t(band) * std::size_t(source.width()) * 3;
    std::vector<std::vector<float>> samples(lights.size(), std::vector<float>(bandValues));
    std::vector<ptm::ImageView> views(lights.size());
    // Sampling is the costly part (lights x pixels): spread the lights over threads. Each light's
    // samples are computed alone, so the result does not depend on the thread count.
    const std::size_t threads = std::min<std::size_t>(std::size_t(ptm::resolveThreads(args.threads())), lights.size());
    for (int y0 = 0; y0 < source.height(); y0 += band) {
        const int y1 = std::min(source.height(), y0 + band);
        auto work = [&](std::size_t t) {
            for (std::size_t l = t; l < lights.size(); l += threads)
                source.sample(lights[l], y0, y1, samples[l].data());
        };
        std::vector<std::thread> pool;
        for (std::size_t t = 1; t < threads; ++t) pool.emplace_back(work, t);
        work(0);
        for (auto& th : pool) th.join();
        for (std::size_t l = 0; l < lights.size(); ++l)
            views[l] = ptm::ImageView::packed(samples[l].data(), source.width(), y1 - y0, 3, ptm::SampleType::F32);
        addAll(views, y0);
        progress.update(double(y1) / source.height());
    }
}

// A fitter of `Options` fed with the source's samples under diskLights(lightCount): the setup
// fitPtmTo and fitHshTo share. `configure` sets the options particular to the fit.
template <typename Fitter, typename Options, typename Configure, typename Finish>
auto fitTo(const ptm::Reflectance& source, int lightCount, const Args& args, const char* what, Configure&& configure,
           Finish&& finish) {
    const std::vector<ptm::Vec3> lights = diskLights(lightCount);
    Progress progress(what, args.quiet());
    Options options;
    configure(options);
    options.exec.threads = args.threads();
    Fitter fitter(source.width(), source.height(), lights, options);
    int band = 64;  // rows per batch of samples; a PTM fitter says which bands it accumulates
    if constexpr (requires { fitter.bandRows(); }) band = fitter.bandRows();
    streamSamples(source, lights, band, args, progress,
                  [&](const std::vector<ptm::ImageView>& views, int y0) { fitter.addAll(views, y0); });
    return finish(fitter);
}

}  // namespace

ptm::Ptm fitPtmTo(const ptm::Reflectance& source, ptm::PtmFormat kind, int lightCount, const Args& args) {
    return fitTo<ptm::Fitter, ptm::FitParams>(
        source, lightCount, args, "fitting PTM", [&](ptm::FitParams& o) { o.kind = kind; },
        [](ptm::Fitter& f) { return f.finish(); });
}

std::vector<std::uint8_t> fitHshTo(const ptm::Reflectance& source, int order, int lightCount, const Args& args) {
    return fitTo<ptm::HshFitter, ptm::HshFitParams>(
               source, lightCount, args, "fitting HSH", [&](ptm::HshFitParams& o) { o.order = order; },
               [](ptm::HshFitter& f) { return f.finishFile(); })
        .bytes;
}

double refitRmsError(const ptm::Reflectance& source, const ptm::Reflectance& fit, int lightCount) {
    const std::vector<ptm::Vec3> lights = diskLights(lightCount);
    const std::size_t n = std::size_t(source.width()) * std::size_t(source.height()) * 3;
    std::vector<float> a(n), b(n);
    double sum = 0;
    for (const ptm::Vec3& l : lights) {
        source.sample(l, 0, source.height(), a.data());
        fit.sample(l, 0, fit.height(), b.data());
        for (std::size_t k = 0; k < n; ++k) sum += double(a[k] - b[k]) * double(a[k] - b[k]);
    }
    return 255.0 * std::sqrt(sum / (double(n) * double(lights.size())));
}

}  // namespace ptmkit
