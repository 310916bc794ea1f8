// SPDX-License-Identifier: Apache-2.0
// relight / computeNormals: the core's renderer over coefficient Mats, writing BGR rows in place
// (no copy of the coefficients, no conversion of the output). Relighter: the same renderer over a
// planar copy made once.

#include "precomp.hpp"

#include <utility>

#include "ptm/relight.hpp"

namespace cv {
namespace ptm {

namespace {

core::RelightMode coreMode(int mode) {
    switch (mode) {
        case RELIGHT_DEFAULT:
            return core::RelightMode::Default;
        case RELIGHT_DIFFUSE_GAIN:
            return core::RelightMode::DiffuseGain;
        case RELIGHT_SPECULAR:
            return core::RelightMode::Specular;
        case RELIGHT_NORMALS:
            return core::RelightMode::Normals;
        default:
            CV_Error(Error::StsOutOfRange, "relight: unknown mode " + std::to_string(mode));
    }
}

template <class T>
core::RgbBuffer<T> bgrRows(Mat& dst) {
    core::RgbBuffer<T> out;
    out.data = dst.ptr<T>();
    out.rowStride = std::ptrdiff_t(dst.step[0] / sizeof(T));
    out.bgr = true;
    return out;
}

/// The body of relight and Relighter::relight: checks the options, renders `view` into dst. Core
/// errors name `where` (the public function), not this helper.
void renderInto(const detail::Where& where, const core::CoeffView& view, Size size, const Vec3f& light, OutputArray dst,
                int mode, int ddepth, const RelightParams& params) {
    CV_Check(ddepth, ddepth == CV_8U || ddepth == CV_32F, "relight: ddepth must be CV_8U or CV_32F");
    core::RelightParams p;
    p.mode = coreMode(mode);
    p.gain = params.gain;
    p.kd = params.kd;
    p.ks = params.ks;
    p.exponent = params.exponent;
    dst.create(size, CV_MAKETYPE(ddepth, 3));
    Mat out = dst.getMat();
    const core::Vec3 l{light[0], light[1], light[2]};
    detail::callCore(where, [&] {
        if (ddepth == CV_8U)
            core::relight(view, l, p, bgrRows<std::uint8_t>(out), detail::exec());
        else
            core::relight(view, l, p, bgrRows<float>(out), detail::exec());
    });
}

/// The coefficients in the core's planar layout, owned; rendering only reads them, so concurrent
/// relight() calls share them without locking.
class RelighterImpl final : public Relighter {
public:
    explicit RelighterImpl(core::Ptm ptm) : ptm_(std::move(ptm)) {}

    void relight(const Vec3f& light, OutputArray dst, int mode, int ddepth,
                 const RelightParams& params) const override {
        renderInto(CV_PTM_HERE, core::CoeffView::of(ptm_), Size(ptm_.width(), ptm_.height()), light, dst, mode, ddepth,
                   params);
    }
    bool empty() const override { return ptm_.empty(); }
    String getDefaultName() const override { return "PTM.Relighter"; }

private:
    const core::Ptm ptm_;
};

}  // namespace

void relight(InputArray coeffs, const Vec3f& light, OutputArray dst, int mode, int ddepth,
             const RelightParams& params) {
    const Mat src = coeffs.getMat();
    // dst never has the coefficients' type, so create() reallocates even when dst is coeffs
    // (src keeps the old buffer alive).
    renderInto(CV_PTM_HERE, detail::coeffView(src, "coeffs"), src.size(), light, dst, mode, ddepth, params);
}

Ptr<Relighter> createRelighter(InputArray coeffs) {
    const Mat src = coeffs.getMat();
    const core::CoeffView view = detail::coeffView(src, "createRelighter: coeffs");
    return makePtr<RelighterImpl>(detail::callCore(CV_PTM_HERE, [&] { return core::toPtm(view); }));
}

void computeNormals(InputArray coeffs, OutputArray normals) {
    const Mat src = coeffs.getMat();
    const core::CoeffView view = detail::coeffView(src, "coeffs");
    normals.create(src.size(), CV_32FC3);
    Mat out = normals.getMat();
    core::RgbBuffer<float> rows = bgrRows<float>(out);
    rows.bgr = false;  // normals are vectors (x, y, z), not colors
    detail::callCore(CV_PTM_HERE, [&] { core::computeNormals(view, rows, detail::exec()); });
}

}  // namespace ptm
}  // namespace cv
