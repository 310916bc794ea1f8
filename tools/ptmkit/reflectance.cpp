#include "reflectance.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

#include "inputs.hpp"
#include "ptm/error.hpp"
#include "ptm/fit.hpp"
#include "ptm/hsh_fit.hpp"

namespace ptmkit {
namespace {

class PtmReflectance final : public Reflectance {
public:
    explicit PtmReflectance(ptm::Ptm p) : ptm_(std::move(p)) {}
    int width() const override { return ptm_.width(); }
    int height() const override { return ptm_.height(); }
    std::vector<std::uint8_t> relight8(ptm::Vec3 light, const ptm::RelightParams& params,
                                       const ptm::Exec& exec) const override {
        return ptm::relight8(ptm_, light, params, exec);
    }
    std::vector<float> relightFloat(ptm::Vec3 light, const ptm::RelightParams& params,
                                    const ptm::Exec& exec) const override {
        return ptm::relightFloat(ptm_, light, params, exec);
    }
    void sample(ptm::Vec3 light, int y0, int y1, float* o) const override {
        const std::size_t w = std::size_t(ptm_.width());
        float u, v;
        ptm::lightToUV(light, u, v);
        for (std::size_t i = std::size_t(y0) * w, k = 0; i < std::size_t(y1) * w; ++i, k += 3) {
            if (ptm_.kind() == ptm::Kind::Lrgb) {
                const float lum = polynomialAt(ptm_, 0, i, u, v);
                for (int c = 0; c < 3; ++c) o[k + c] = ptm_.plane(ptm::lrgbColourPlane(c))[i] * lum;
            } else {
                for (int c = 0; c < 3; ++c) o[k + c] = polynomialAt(ptm_, ptm::rgbCoeffPlane(c, 0), i, u, v);
            }
        }
    }

private:
    ptm::Ptm ptm_;
};

}  // namespace

std::unique_ptr<Reflectance> reflectanceOf(ptm::Ptm ptm) { return std::make_unique<PtmReflectance>(std::move(ptm)); }

std::unique_ptr<Reflectance> loadReflectance(const std::string& path, const Args& args) {
    if (inputTypeFor(path) == InputType::Rti) return loadHshReflectance(path, args);
    return reflectanceOf(loadPtm(path, args));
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
void streamSamples(const Reflectance& source, const std::vector<ptm::Vec3>& lights, int maxBand, const Args& args,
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
            for (std::size_t l = t; l < lights.size(); l += threads) source.sample(lights[l], y0, y1, samples[l].data());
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

}  // namespace

ptm::Ptm fitPtmTo(const Reflectance& source, ptm::Kind kind, int lightCount, const Args& args) {
    const std::vector<ptm::Vec3> lights = diskLights(lightCount);
    Progress progress("fitting PTM", args.quiet());
    ptm::FitOptions options;
    options.kind = kind;
    options.exec.threads = args.threads();
    ptm::Fitter fitter(source.width(), source.height(), lights, options);
    streamSamples(source, lights, fitter.bandRows(), args, progress,
                  [&](const std::vector<ptm::ImageView>& views, int y0) { fitter.addAll(views, y0); });
    return fitter.finish();
}

ptm::Rti fitHshTo(const Reflectance& source, int order, int lightCount, const Args& args) {
    const std::vector<ptm::Vec3> lights = diskLights(lightCount);
    Progress progress("fitting HSH", args.quiet());
    ptm::HshFitOptions options;
    options.order = order;
    options.exec.threads = args.threads();
    ptm::HshFitter fitter(source.width(), source.height(), lights, options);
    streamSamples(source, lights, 64, args, progress,
                  [&](const std::vector<ptm::ImageView>& views, int y0) { fitter.addAll(views, y0); });
    return fitter.finish().rti;
}

}  // namespace ptmkit
