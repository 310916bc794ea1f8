// SPDX-License-Identifier: Apache-2.0
#include "ptm/reflectance.hpp"

#include <algorithm>
#include <cctype>
#include <string>

#include "ptm/coeff_image.hpp"
#include "ptm/error.hpp"
#include "ptm/file_io.hpp"
#include "ptm/format.hpp"

namespace ptm {

ReflectanceFormat sniffReflectance(std::string_view s) {
    if (s.substr(0, 3) == "\xEF\xBB\xBF") s.remove_prefix(3);     // both formats tolerate a UTF-8 BOM
    if (s.substr(0, 4) == "PTM_") return ReflectanceFormat::Ptm;  // the reader names an unknown version precisely
    while (!s.empty() && s.front() == '#') {
        const std::size_t eol = s.find('\n');
        if (eol == std::string_view::npos) return ReflectanceFormat::Unknown;
        s.remove_prefix(eol + 1);
    }
    const std::size_t eol = s.find('\n');
    std::string_view line = s.substr(0, eol);
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) line.remove_suffix(1);
    return eol != std::string_view::npos && line == "3" ? ReflectanceFormat::Rti : ReflectanceFormat::Unknown;
}

Reflectance::Reflectance(Ptm p, const std::string& name) {
    if (p.empty()) throw Error("an empty PTM has nothing to relight", name, "ptm");
    ptm_ = std::make_shared<const Ptm>(std::move(p));
}

Reflectance::Reflectance(Rti r, const std::string& name) {
    if (r.bands != 1 && r.bands != 3)
        throw Error("HSH files of 1 or 3 bands can be relit, this one has " + std::to_string(r.bands), name, "bands");
    if ((r.terms != 1 && r.terms != 4 && r.terms != 9) || r.width < 1 || r.height < 1 ||
        r.coeffs.size() != r.pixelCount() * std::size_t(r.bands) * std::size_t(r.terms))
        throw Error("not a valid HSH image (sizes or terms)", name, "rti");
    rti_ = std::make_shared<const Rti>(std::move(r));
}

Reflectance::Reflectance(WebRti w, const std::string& name) {
    if (w.width < 1 || w.height < 1 || w.planes.size() != std::size_t(w.nplanes) * w.pixelCount())
        throw Error("not a valid web RTI (sizes)", name, "planes");
    if (webIsPtm(w)) ptm_ = std::make_shared<const Ptm>(webToPtm(w));
    if (webIsRti(w)) rti_ = std::make_shared<const Rti>(webToRti(w));
    web_ = std::make_shared<const WebRti>(std::move(w));
}

namespace {
bool endsWithRti(const std::string& name) {
    return name.size() >= 4 && std::equal(name.end() - 4, name.end(), ".rti", [](char a, char b) {
               return char(std::tolower(static_cast<unsigned char>(a))) == b;
           });
}
}  // namespace

Reflectance Reflectance::decode(std::span<const std::uint8_t> bytes, const std::string& name, const Exec& exec) {
    const std::size_t head = std::min<std::size_t>(bytes.size(), 4096);
    ReflectanceFormat f = sniffReflectance(std::string_view(reinterpret_cast<const char*>(bytes.data()), head));
    if (f == ReflectanceFormat::Unknown) f = endsWithRti(name) ? ReflectanceFormat::Rti : ReflectanceFormat::Ptm;
    if (f == ReflectanceFormat::Rti) return Reflectance(decodeRti(bytes, name), name);
    return Reflectance(decodePtm(bytes, name, exec), name);
}

Reflectance Reflectance::read(const std::string& path, const Exec& exec) {
    if (isWebRtiPath(path)) return Reflectance(readWebRti(path, exec), path);
    return decode(readFileBytes(path), path, exec);
}

int Reflectance::width() const noexcept { return web_ ? web_->width : ptm_ ? ptm_->width() : rti_->width; }
int Reflectance::height() const noexcept { return web_ ? web_->height : ptm_ ? ptm_->height() : rti_->height; }

namespace {
// The web RTI's own rendering: OpenLIME's default mode, or its normals as (n + 1) / 2.
std::vector<float> webRelightFloat(const WebRti& w, Vec3 light, const RelightParams& params, const Exec& exec) {
    if (params.mode == RelightMode::Normals) {
        webLightWeights(w, light);  // validates the light, as the other formats do
        std::vector<float> n = computeNormals(w, exec);
        for (float& v : n) v = (v + 1) * 0.5f;
        return n;
    }
    if (params.mode != RelightMode::Default)
        throw Error(std::string("this mode needs a PTM or an HSH RTI; a ") + webTypeName(w.type) + " " +
                        webColourspaceName(w.colourspace) + " web RTI has the default mode and normals",
                    {}, "mode");
    std::vector<float> out(w.pixelCount() * 3);
    relightWebRows(w, light, 0, w.height, out.data());
    for (float& v : out) v = std::clamp(v, 0.0f, 1.0f);
    return out;
}
bool webRenders(const std::shared_ptr<const WebRti>& w, const std::shared_ptr<const Ptm>& p,
                const std::shared_ptr<const Rti>& r, const RelightParams& params) {
    return w && (params.mode == RelightMode::Default || (!p && !r));
}
}  // namespace

Image8 Reflectance::relight8(Vec3 light, const RelightParams& params, const Exec& exec) const {
    if (webRenders(web_, ptm_, rti_, params)) {
        if (params.mode == RelightMode::Default) return relightWeb8(*web_, light, exec);
        const std::vector<float> f = webRelightFloat(*web_, light, params, exec);
        Image8 img(width(), height());
        for (std::size_t k = 0; k < f.size(); ++k) img.pixels[k] = std::uint8_t(f[k] * 255.0f + 0.5f);
        return img;
    }
    return ptm_ ? ptm::relight8(*ptm_, light, params, exec) : ptm::relight8(*rti_, light, params, exec);
}

std::vector<float> Reflectance::relightFloat(Vec3 light, const RelightParams& params, const Exec& exec) const {
    if (webRenders(web_, ptm_, rti_, params)) return webRelightFloat(*web_, light, params, exec);
    return ptm_ ? ptm::relightFloat(*ptm_, light, params, exec) : ptm::relightFloat(*rti_, light, params, exec);
}

void Reflectance::sample(Vec3 light, int y0, int y1, float* o) const {
    if (y0 < 0 || y1 > height() || y0 >= y1) throw Error("sample rows outside the image", {}, "rows");
    if (web_) {
        relightWebRows(*web_, light, y0, y1, o);
        return;
    }
    const std::size_t w = std::size_t(width());
    if (ptm_) {
        const Ptm& p = *ptm_;
        const LightUV uv = lightToUV(light);
        const float u = uv.lu, v = uv.lv;  // not a structured binding: clang 14 cannot capture one in a lambda
        auto polynomial = [&](int base, std::size_t i) {
            float a[6];
            for (int k = 0; k < 6; ++k) a[k] = p.plane(base + k)[i];
            return evalPolynomial(a, u, v);
        };
        for (std::size_t i = std::size_t(y0) * w, k = 0; i < std::size_t(y1) * w; ++i, k += 3) {
            if (p.kind() == PtmFormat::Lrgb) {
                const float lum = polynomial(0, i);
                for (int c = 0; c < 3; ++c) o[k + c] = p.plane(lrgbColourPlane(c))[i] * lum;
            } else {
                for (int c = 0; c < 3; ++c) o[k + c] = polynomial(rgbCoeffPlane(c, 0), i);
            }
        }
        return;
    }
    const Rti& r = *rti_;
    const auto basis = hshBasis(light);
    for (int c = 0; c < 3; ++c) {
        const int band = std::min(c, r.bands - 1);
        for (std::size_t i = std::size_t(y0) * w, k = 0; i < std::size_t(y1) * w; ++i, k += 3) {
            float sum = 0;
            for (int t = 0; t < r.terms; ++t) sum += r.plane(band, t)[i] * basis[std::size_t(t)];
            o[k + std::size_t(c)] = sum;
        }
    }
}

std::vector<float> Reflectance::computeNormals(const Exec& exec) const {
    if (web_ && !ptm_ && !rti_) return ptm::computeNormals(*web_, exec);
    return ptm_ ? ptm::computeNormals(*ptm_, exec) : ptm::computeNormals(*rti_, exec);
}

int Reflectance::coefficientChannels() const noexcept {
    return ptm_ ? ptm_->planes() : rti_ ? rti_->bands * rti_->terms : web_->nplanes;
}

std::vector<std::string> Reflectance::coefficientChannelNames() const {
    if (!ptm_ && !rti_) {
        std::vector<std::string> names;
        for (int p = 0; p < web_->nplanes; ++p) names.push_back("plane" + std::to_string(p));
        return names;
    }
    return ptm_ ? coeffChannelNames(ptm_->kind()) : rtiChannelNames(rti_->bands, rti_->terms);
}

void Reflectance::coefficientRows(int y0, int y1, float* out, std::ptrdiff_t rowStride) const {
    if (ptm_)
        interleaveRows(*ptm_, y0, y1, out, rowStride);
    else if (!rti_)
        interleavePlanarRows(web_->planes.data(), web_->nplanes, web_->width, web_->height, y0, y1, out, rowStride);
    else
        interleavePlanarRows(rti_->coeffs.data(), coefficientChannels(), rti_->width, rti_->height, y0, y1, out,
                             rowStride);
}

}  // namespace ptm
