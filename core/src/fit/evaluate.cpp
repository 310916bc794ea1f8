// SPDX-License-Identifier: Apache-2.0
// Fit quality: relit PTM vs photos, per image, with closed-form leave-one-out (see fit.hpp).
#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "fit/fit_detail.hpp"
#include "parallel/parallel.hpp"
#include "ptm/error.hpp"

namespace ptm {

struct FitEvaluator::Impl {
    const Ptm* ptm = nullptr;
    FitParams opt;
    detail::Design design;
    bool loo = false, wantImage = false;
    int n = 0, w = 0, h = 0;
    std::vector<double> sse, looSse;  // per image and row: sums are taken in a fixed order
    std::vector<std::uint8_t> seen;   // per image and row
    std::vector<float> errorSum;      // per pixel, over images and channels
};

FitEvaluator::FitEvaluator(const Ptm& ptm, std::span<const Vec3> lights, const FitParams& options, bool leaveOneOut,
                           bool errorImage)
    : impl_(nullptr) {
    if (ptm.empty()) throw Error("cannot evaluate an empty PTM");
    auto im = std::make_unique<Impl>();
    const auto checked = checkLights(lights);
    im->design = detail::makeDesign(checked);
    im->n = int(checked.size());
    im->ptm = &ptm;
    im->opt = options;
    if (im->opt.gains.empty()) im->opt.gains.assign(std::size_t(im->n), 1.0f);
    if (int(im->opt.gains.size()) != im->n)
        throw Error(std::to_string(im->opt.gains.size()) + " gains for " + std::to_string(im->n) + " images", {},
                    "gains");
    im->loo = leaveOneOut;
    im->wantImage = errorImage;
    im->w = ptm.width();
    im->h = ptm.height();
    if (leaveOneOut) {
        if (options.trimDark + options.trimBright > 0)
            throw Error("leave-one-out is not available for trimmed fits (their weights differ per pixel)", {},
                        "leave-one-out");
        for (int i = 0; i < im->n; ++i)
            if (im->design.hat[std::size_t(i)] > 1.0 - 1e-6)
                throw Error("image " + std::to_string(i) +
                                " cannot be left out: the other lights do not determine the fit (need more or "
                                "better spread lights; at least 7)",
                            {}, "leave-one-out");
    }
    im->sse.assign(std::size_t(im->n) * im->h, 0.0);
    im->looSse.assign(std::size_t(im->n) * im->h, 0.0);
    im->seen.assign(std::size_t(im->n) * im->h, 0);
    if (errorImage) im->errorSum.assign(ptm.pixelCount(), 0.0f);
    impl_ = std::move(im);
}

FitEvaluator::~FitEvaluator() = default;

void FitEvaluator::add(int index, const ImageView& v, int y0) {
    auto& im = *impl_;
    if (index < 0 || index >= im.n)
        throw Error("image index " + std::to_string(index) + " outside 0.." + std::to_string(im.n - 1));
    const std::string what = "image " + std::to_string(index);
    if (y0 < 0 || y0 + v.height > im.h)
        throw Error(what + ": rows " + std::to_string(y0) + ".." + std::to_string(y0 + v.height) +
                    " outside the image");
    detail::checkView(v, im.w, v.height, what);
    for (int y = y0; y < y0 + v.height; ++y) {
        auto& s = im.seen[std::size_t(index) * im.h + y];
        if (s) throw Error(what + ": row " + std::to_string(y) + " evaluated twice");
        s = 1;
    }
    const detail::SampleConverter conv(v.type, im.opt.linearize);
    const float gain = im.opt.gains[std::size_t(index)];
    const auto& row = im.design.rows[std::size_t(index)];
    const double hii = im.design.hat[std::size_t(index)];
    const float looGain = im.loo ? float(1.0 / (1.0 - hii)) : 1.0f;
    const Ptm& p = *im.ptm;
    const bool lrgb = p.kind() == PtmFormat::Lrgb;
    detail::parallelFor(v.height, std::max(1, 4096 / im.w), im.opt.exec, [&](std::int64_t r0, std::int64_t r1) {
        std::vector<float> buf(std::size_t(im.w) * 3);
        float* dst[3] = {buf.data(), buf.data() + im.w, buf.data() + 2 * im.w};
        for (std::int64_t r = r0; r < r1; ++r) {
            const int y = y0 + int(r);
            conv.load(v, int(r), 0, im.w, dst, true);
            if (v.channels == 1) std::copy(dst[0], dst[0] + im.w, dst[1]), std::copy(dst[0], dst[0] + im.w, dst[2]);
            double sse = 0, loo = 0;
            for (int x = 0; x < im.w; ++x) {
                const std::size_t q = std::size_t(y) * im.w + x;
                double e2 = 0, l2 = 0;
                if (lrgb) {
                    double lum = 0, cc = 0, ic = 0;
                    for (int k = 0; k < 6; ++k) lum += row[k] * p.plane(k)[q];
                    for (int c = 0; c < 3; ++c) {
                        const double col = p.plane(6 + c)[q];
                        cc += col * col, ic += dst[c][x] * gain * col;
                    }
                    const double yi = cc > 1e-12 ? ic / cc : 0.0;  // the photo's luminance along C
                    for (int c = 0; c < 3; ++c) {
                        const double col = p.plane(6 + c)[q], s = dst[c][x] * gain;
                        const double e = s - col * lum;
                        e2 += e * e;
                        // Without image i the luminance residual grows by 1/(1 − h_ii); the
                        // part of the photo off the colour axis is unexplained either way.
                        const double el = (s - col * yi) + col * (yi - lum) * looGain;
                        l2 += el * el;
                    }
                } else {
                    for (int c = 0; c < 3; ++c) {
                        double pred = 0;
                        for (int k = 0; k < 6; ++k) pred += row[k] * p.plane(rgbCoeffPlane(c, k))[q];
                        const double e = dst[c][x] * gain - pred;
                        e2 += e * e;
                        l2 += e * e * double(looGain) * looGain;
                    }
                }
                sse += e2, loo += l2;
                if (im.wantImage) im.errorSum[q] += float(e2);
            }
            im.sse[std::size_t(index) * im.h + y] = sse;
            im.looSse[std::size_t(index) * im.h + y] = loo;
        }
    });
}

FitReport FitEvaluator::report() const {
    const auto& im = *impl_;
    for (int i = 0; i < im.n; ++i)
        for (int y = 0; y < im.h; ++y)
            if (!im.seen[std::size_t(i) * im.h + y])
                throw Error("image " + std::to_string(i) + ": row " + std::to_string(y) + " was never evaluated");
    FitReport r;
    r.width = im.w;
    r.height = im.h;
    const double samples = double(im.w) * im.h * 3;
    double total = 0, totalLoo = 0;
    for (int i = 0; i < im.n; ++i) {
        double s = 0, l = 0;
        for (int y = 0; y < im.h; ++y)
            s += im.sse[std::size_t(i) * im.h + y], l += im.looSse[std::size_t(i) * im.h + y];
        r.imageRmse.push_back(std::sqrt(s / samples));
        if (im.loo) r.leaveOneOutRmse.push_back(std::sqrt(l / samples));
        total += s, totalLoo += l;
    }
    r.rmse = std::sqrt(total / (samples * im.n));
    if (im.loo) r.leaveOneOutTotal = std::sqrt(totalLoo / (samples * im.n));
    if (im.wantImage) {
        r.errorImage.resize(im.errorSum.size());
        for (std::size_t q = 0; q < im.errorSum.size(); ++q)
            r.errorImage[q] = std::sqrt(im.errorSum[q] / (3.0f * im.n));
    }
    return r;
}

FitReport evaluateFit(const Ptm& ptm, std::span<const ImageView> images, std::span<const Vec3> lights,
                      const FitParams& options, bool leaveOneOut, bool errorImage) {
    if (images.size() != lights.size())
        throw Error(std::to_string(images.size()) + " images for " + std::to_string(lights.size()) + " lights");
    FitEvaluator ev(ptm, lights, options, leaveOneOut, errorImage);
    for (std::size_t i = 0; i < images.size(); ++i) ev.add(int(i), images[i]);
    return ev.report();
}

}  // namespace ptm
