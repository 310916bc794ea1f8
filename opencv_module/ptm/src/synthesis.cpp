// SPDX-License-Identifier: Apache-2.0
// synthesizePTM / applySynthesisMap: the core's quilting engine over coefficient Mats; the
// source-coordinate map travels as a CV_32FC2 Mat.

#include "precomp.hpp"

#include <cmath>
#include <string>

#include "params_fields.hpp"
#include "ptm/synth.hpp"

namespace cv {
namespace ptm {

namespace {

// The cv enums are numbered like the core's, so a checked cast converts them.
static_assert(int(core::SeamMode::Cut) == SEAM_CUT && int(core::SeamMode::Blend) == SEAM_BLEND, "seam");
static_assert(int(core::SearchMode::Fast) == SEARCH_FAST && int(core::SearchMode::Brute) == SEARCH_BRUTE, "search");
static_assert(int(core::FeatureSpace::Orthonormal) == FEATURE_ORTHONORMAL &&
                  int(core::FeatureSpace::Raw) == FEATURE_RAW &&
                  int(core::FeatureSpace::Appearance) == FEATURE_APPEARANCE,
              "featureSpace");
static_assert(int(core::Basis::Legendre) == BASIS_LEGENDRE && int(core::Basis::Disk) == BASIS_DISK, "basis");

template <class E>
E enumValue(int value, int count, const char* field) {
    if (value < 0 || value >= count)
        CV_Error(Error::StsOutOfRange,
                 std::string("SynthesisParams::") + field + " has no value " + std::to_string(value));
    return E(value);
}

// The conversions CV_PTM_SYNTHESIS_PARAMS_FIELDS names, from a module field to its core member.
template <class T>
T asIs(T value, const char*) {
    return value;
}
core::SeamMode seamMode(int value, const char* field) { return enumValue<core::SeamMode>(value, 2, field); }
core::SearchMode searchMode(int value, const char* field) { return enumValue<core::SearchMode>(value, 2, field); }
core::FeatureSpace featureSpace(int value, const char* field) { return enumValue<core::FeatureSpace>(value, 3, field); }
core::Basis basis(int value, const char* field) { return enumValue<core::Basis>(value, 2, field); }
// Negative seeds are used as their 64-bit two's complement.
std::uint64_t seedBits(int value, const char*) { return std::uint64_t(std::int64_t(value)); }

core::SynthesisParams coreParams(const SynthesisParams& p) {
    core::SynthesisParams c;
#define CV_PTM_CONVERT_FIELD(field, member, convert) c.member = convert(p.field, #field);
    CV_PTM_SYNTHESIS_PARAMS_FIELDS(CV_PTM_CONVERT_FIELD)
#undef CV_PTM_CONVERT_FIELD
    c.exec = detail::exec();
    return c;
}

}  // namespace

void synthesizePTM(InputArray example, Size size, OutputArray result, const SynthesisParams& params, OutputArray map) {
    const Mat src = example.getMat();
    detail::coeffFormat(src, "synthesizePTM: example");
    CV_CheckGT(size.width, 0, "synthesizePTM: size must be positive");
    CV_CheckGT(size.height, 0, "synthesizePTM: size must be positive");
    const core::SynthesisParams p = coreParams(params);
    const core::SynthesisResult r = detail::callCore(CV_PTM_HERE, [&] {
        return core::synthesize(core::toPtm(detail::coeffView(src, "synthesizePTM: example")), size.width, size.height,
                                p);
    });
    detail::toMat(r.ptm, result);
    if (map.needed()) {
        map.create(size, CV_32FC2);
        Mat m = map.getMat();
        for (int y = 0; y < size.height; ++y) {
            Vec2f* row = m.ptr<Vec2f>(y);
            const std::size_t base = std::size_t(y) * std::size_t(size.width);
            for (int x = 0; x < size.width; ++x)
                row[x] =
                    Vec2f(float(r.map.sourceX[base + std::size_t(x)]), float(r.map.sourceY[base + std::size_t(x)]));
        }
    }
}

void applySynthesisMap(InputArray map, InputArray src, OutputArray dst) {
    const Mat m = map.getMat(), image = src.getMat();
    if (m.empty()) CV_Error(Error::StsBadArg, "applySynthesisMap: map is empty");
    if (image.empty()) CV_Error(Error::StsBadArg, "applySynthesisMap: src is empty");
    CV_CheckTypeEQ(m.type(), CV_32FC2, "applySynthesisMap: map must be CV_32FC2 (x, y) source coordinates");
    const int depth = image.depth();
    CV_Check(depth, depth == CV_8U || depth == CV_16U || depth == CV_16S || depth == CV_32F,
             "applySynthesisMap: src must be CV_8U, CV_16U, CV_16S or CV_32F (copied exactly through float)");
    CV_CheckEQ(image.dims, 2, "applySynthesisMap: src must be 2-D");

    // A map read back from a Mat has no block recipe: the core copies each pixel from its source.
    core::SynthesisMap sm;
    sm.width = m.cols;
    sm.height = m.rows;
    sm.exampleWidth = image.cols;
    sm.exampleHeight = image.rows;
    const std::size_t n = std::size_t(m.cols) * std::size_t(m.rows);
    sm.sourceX.resize(n);
    sm.sourceY.resize(n);
    sm.weight.assign(n, 1.0f);
    for (int y = 0; y < m.rows; ++y) {
        const Vec2f* row = m.ptr<Vec2f>(y);
        for (int x = 0; x < m.cols; ++x) {
            const float sx = row[x][0], sy = row[x][1];
            if (!(sx >= 0 && sy >= 0 && sx < float(image.cols) && sy < float(image.rows)) || sx != std::floor(sx) ||
                sy != std::floor(sy))
                CV_Error(Error::StsOutOfRange,
                         "applySynthesisMap: map(" + std::to_string(y) + ", " + std::to_string(x) + ") = (" +
                             std::to_string(sx) + ", " + std::to_string(sy) + ") is not an integral pixel of the " +
                             std::to_string(image.cols) + "×" + std::to_string(image.rows) + " src");
            sm.sourceX[std::size_t(y) * std::size_t(m.cols) + std::size_t(x)] = int(sx);
            sm.sourceY[std::size_t(y) * std::size_t(m.cols) + std::size_t(x)] = int(sy);
        }
    }

    Mat values;  // packed floats: the core's image layout
    image.convertTo(values, CV_32F);
    const int channels = image.channels();
    const std::vector<float> out = detail::callCore(CV_PTM_HERE, [&] {
        return core::applySynthesisMap(sm, {values.ptr<float>(), values.total() * std::size_t(channels)}, image.cols,
                                       image.rows, channels, detail::exec());
    });
    const Mat wrapped(m.rows, m.cols, CV_MAKETYPE(CV_32F, channels), const_cast<float*>(out.data()));
    wrapped.convertTo(dst, depth);
}

}  // namespace ptm
}  // namespace cv
