// HSH .rti inputs (Universal RTI hemispherical harmonics), read and relit by the core (ptm/rti.hpp).
#include <algorithm>
#include <cmath>

#include "reflectance.hpp"
#include "ptm/error.hpp"
#include "ptm/format.hpp"
#include "ptm/rti.hpp"

namespace ptmkit {
namespace {

std::string bandName(const ptm::Rti& r, int b) {
    static const char* rgb[] = {"R", "G", "B"};
    return r.bands == 3 ? rgb[b] : "band" + std::to_string(b);
}

class HshReflectance final : public Reflectance {
public:
    HshReflectance(ptm::Rti rti, const std::string& path) : rti_(std::move(rti)) {
        if (rti_.bands != 1 && rti_.bands != 3)
            throw ptm::Error("ptmkit relights 1- or 3-band HSH files, this one has " + std::to_string(rti_.bands) +
                                 " bands",
                             path);
    }
    int width() const override { return rti_.width; }
    int height() const override { return rti_.height; }
    std::vector<std::uint8_t> relight8(ptm::Vec3 light, const ptm::RelightParams& params,
                                       const ptm::Exec& exec) const override {
        return ptm::relightRti8(rti_, light, params, exec);
    }
    std::vector<float> relightFloat(ptm::Vec3 light, const ptm::RelightParams& params,
                                    const ptm::Exec& exec) const override {
        return ptm::relightRtiFloat(rti_, light, params, exec);
    }
    // Unclamped band sums (the fit must see the function, not its clipped rendering); a gray
    // file repeats its band in R, G and B.
    void sample(ptm::Vec3 light, int y0, int y1, float* o) const override {
        const std::size_t w = std::size_t(rti_.width);
        const auto basis = ptm::hshBasis(light);
        for (int c = 0; c < 3; ++c) {
            const int band = std::min(c, rti_.bands - 1);
            for (std::size_t i = std::size_t(y0) * w, k = 0; i < std::size_t(y1) * w; ++i, k += 3) {
                float sum = 0;
                for (int t = 0; t < rti_.terms; ++t) sum += rti_.plane(band, t)[i] * basis[std::size_t(t)];
                o[k + std::size_t(c)] = sum;
            }
        }
    }

private:
    ptm::Rti rti_;
};
}  // namespace

std::unique_ptr<Reflectance> loadHshReflectance(const std::string& path, const Args&) {
    return std::make_unique<HshReflectance>(ptm::readRti(path), path);
}

// The core has no header-only .rti reader, and decoding one is quick: --header-only decodes too.
ReportValue describeRtiFile(const std::string& path, bool) {
    const auto bytes = ptm::readFileBytes(path);
    const ptm::Rti r = ptm::decodeRti(bytes, path);
    ReportValue v = ReportValue::object();
    v.set("file", path);
    v.set("bytes", bytes.size());
    v.set("format", "HSH RTI");
    v.set("width", r.width);
    v.set("height", r.height);
    v.set("bands", r.bands);
    v.set("terms", r.terms);
    v.set("order", int(std::lround(std::sqrt(double(r.terms)))));
    // Each term's byte grid: value = byte / 255 * scale + bias.
    v.set("scale", ReportValue::arrayOf(r.scale));
    v.set("bias", ReportValue::arrayOf(r.bias));
    v.set("decoded", true);
    ReportValue& planes = v.set("planes", ReportValue::object());
    for (int b = 0; b < r.bands; ++b)
        for (int t = 0; t < r.terms; ++t)
            planes.set(bandName(r, b) + ".h" + std::to_string(t), planeStats(r.plane(b, t), r.pixelCount()));
    return v;
}

}  // namespace ptmkit
