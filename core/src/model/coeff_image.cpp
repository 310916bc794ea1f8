// SPDX-License-Identifier: Apache-2.0
#include "ptm/coeff_image.hpp"

#include <algorithm>
#include <string>

#include "ptm/error.hpp"

namespace ptm {
namespace {

std::string rangeText(int y0, int y1) { return std::to_string(y0) + ".." + std::to_string(y1); }

/// Fills order[p] with the channel named like plane p (or -1); returns how many were found.
std::size_t matchNames(PtmFormat kind, const std::vector<std::string>& names, std::vector<int>& order,
                       std::string& firstMissing) {
    const std::vector<std::string> expected = coeffChannelNames(kind);
    order.assign(expected.size(), -1);
    std::size_t found = 0;
    for (std::size_t p = 0; p < expected.size(); ++p) {
        const auto it = std::find(names.begin(), names.end(), expected[p]);
        if (it != names.end()) {
            order[p] = int(it - names.begin());
            ++found;
        } else if (firstMissing.empty()) {
            firstMissing = expected[p];
        }
    }
    return found;
}

}  // namespace

std::vector<std::string> coeffChannelNames(PtmFormat kind) {
    static const char* const coeff[6] = {"a0", "a1", "a2", "a3", "a4", "a5"};
    static const char* const colour[3] = {"R", "G", "B"};
    std::vector<std::string> names;
    if (kind == PtmFormat::Lrgb) {
        names.assign(coeff, coeff + 6);
        names.insert(names.end(), colour, colour + 3);
    } else {
        for (const char* c : colour)
            for (const char* a : coeff) names.push_back(std::string(c) + "." + a);
    }
    return names;
}

CoeffChannels findCoeffChannels(const std::vector<std::string>& names) {
    CoeffChannels rgb{PtmFormat::Rgb, {}}, lrgb{PtmFormat::Lrgb, {}};
    std::string missingRgb, missingLrgb;
    const std::size_t foundRgb = matchNames(PtmFormat::Rgb, names, rgb.order, missingRgb);
    if (foundRgb == rgb.order.size()) return rgb;
    matchNames(PtmFormat::Lrgb, names, lrgb.order, missingLrgb);
    if (std::count(lrgb.order.begin(), lrgb.order.end(), -1) == 0) return lrgb;
    // Plain R, G, B channels are ordinary colour; only a0..a5 make an image a partial LRGB one.
    const bool someLrgbCoeff = std::any_of(lrgb.order.begin(), lrgb.order.begin() + 6, [](int c) { return c >= 0; });
    if (foundRgb > 0)
        throw Error("coefficient channel '" + missingRgb + "' is missing (other R.a*/G.a*/B.a* channels are present)",
                    {}, "channels");
    if (someLrgbCoeff)
        throw Error("coefficient channel '" + missingLrgb + "' is missing (other a0..a5,R,G,B channels are present)",
                    {}, "channels");
    const int n = int(names.size());
    if (n != planeCount(PtmFormat::Lrgb) && n != planeCount(PtmFormat::Rgb))
        throw Error(
            "a coefficient image has 9 channels (LRGB: a0..a5,R,G,B) or 18 (RGB: R.a0..B.a5), not " + std::to_string(n),
            {}, "channels");
    CoeffChannels positional{n == planeCount(PtmFormat::Lrgb) ? PtmFormat::Lrgb : PtmFormat::Rgb,
                             std::vector<int>(std::size_t(n))};
    for (int p = 0; p < n; ++p) positional.order[std::size_t(p)] = p;
    return positional;
}

CoeffView sliceRows(const CoeffView& v, int y0, int y1) {
    if (y0 < 0 || y1 <= y0 || y1 > v.height)
        throw Error("rows " + rangeText(y0, y1) + " are not a non-empty range inside 0.." + std::to_string(v.height),
                    {}, "rows");
    CoeffView s = v;
    s.height = y1 - y0;
    for (int p = 0; p < planeCount(v.kind); ++p) s.base[std::size_t(p)] = v.base[std::size_t(p)] + y0 * v.rowStride;
    return s;
}

void interleavePlanarRows(const float* planar, int planes, int width, int height, int y0, int y1, float* out,
                          std::ptrdiff_t rowStride) {
    if (planes < 1 || width < 1 || height < 1) throw Error("cannot interleave an empty image", {}, "size");
    if (y0 < 0 || y1 < y0 || y1 > height)
        throw Error("rows " + rangeText(y0, y1) + " are outside 0.." + std::to_string(height), {}, "rows");
    if (rowStride < std::ptrdiff_t(width) * planes)
        throw Error("row stride " + std::to_string(rowStride) + " is smaller than width * planes", {}, "rowStride");
    const std::size_t planeSize = std::size_t(width) * std::size_t(height);
    for (int y = y0; y < y1; ++y) {
        float* row = out + std::ptrdiff_t(y - y0) * rowStride;
        for (int p = 0; p < planes; ++p) {
            const float* src = planar + std::size_t(p) * planeSize + std::size_t(y) * std::size_t(width);
            for (int x = 0; x < width; ++x) row[std::ptrdiff_t(x) * planes + p] = src[x];
        }
    }
}

void interleaveRows(const Ptm& ptm, int y0, int y1, float* out, std::ptrdiff_t rowStride) {
    if (ptm.empty()) throw Error("cannot interleave an empty PTM", {}, "ptm");
    interleavePlanarRows(ptm.data().data(), ptm.planes(), ptm.width(), ptm.height(), y0, y1, out, rowStride);
}

std::vector<std::string> rtiChannelNames(int bands, int terms) {
    if (bands != 3)
        throw Error("RTI coefficient channels are named for 3 bands, not " + std::to_string(bands), {}, "bands");
    if (terms < 1) throw Error("an RTI has at least one term", {}, "terms");
    std::vector<std::string> names;
    for (const char* band : {"R", "G", "B"})
        for (int t = 0; t < terms; ++t) names.push_back(std::string(band) + ".h" + std::to_string(t));
    return names;
}

RtiChannels findRtiChannels(const std::vector<std::string>& names) {
    const int n = int(names.size());
    if (n != 12 && n != 27)
        throw Error(
            "an HSH coefficient image has 12 channels (R.h0..B.h3) or 27 (R.h0..B.h8), not " + std::to_string(n), {},
            "channels");
    RtiChannels c{n / 3, std::vector<int>(std::size_t(n), -1)};
    const std::vector<std::string> want = rtiChannelNames(3, c.terms);
    std::string missing;
    int found = 0;
    for (int p = 0; p < n; ++p) {
        const auto it = std::find(names.begin(), names.end(), want[std::size_t(p)]);
        if (it == names.end()) {
            if (missing.empty()) missing = want[std::size_t(p)];
            continue;
        }
        c.order[std::size_t(p)] = int(it - names.begin());
        ++found;
    }
    if (found == n) return c;
    if (found > 0)
        throw Error("coefficient channel '" + missing + "' is missing (other R.h*/G.h*/B.h* channels are present)", {},
                    "channels");
    for (int p = 0; p < n; ++p) c.order[std::size_t(p)] = p;
    return c;
}

void copyRows(const CoeffView& src, Ptm& dst, int y0) {
    if (src.kind != dst.kind() || src.width != dst.width())
        throw Error("source rows do not match the PTM's kind and width", {}, "rows");
    if (y0 < 0 || src.height < 0 || y0 + src.height > dst.height())
        throw Error("rows " + rangeText(y0, y0 + src.height) + " are outside 0.." + std::to_string(dst.height()), {},
                    "rows");
    for (int p = 0; p < dst.planes(); ++p)
        for (int y = 0; y < src.height; ++y) {
            float* out = dst.plane(p) + std::size_t(y0 + y) * std::size_t(dst.width());
            for (int x = 0; x < src.width; ++x) out[x] = src.at(p, x, y);
        }
}

}  // namespace ptm
