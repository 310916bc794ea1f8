#include "synth/compose.hpp"

#include <string>

#include "ptm/error.hpp"
#include "synth/seams.hpp"

namespace ptm {
namespace detail {
namespace {

void checkMap(const SynthesisMap& m, int exampleW, int exampleH) {
    auto fail = [](const std::string& what) { throw Error(what, {}, "map"); };
    if (m.width <= 0 || m.height <= 0) fail("the synthesis map is empty");
    if (m.exampleWidth != exampleW || m.exampleHeight != exampleH)
        fail("the map indexes a " + std::to_string(m.exampleWidth) + "x" + std::to_string(m.exampleHeight) +
             " example, the image is " + std::to_string(exampleW) + "x" + std::to_string(exampleH));
    if (m.blocks.empty()) {
        const std::size_t n = std::size_t(m.width) * std::size_t(m.height);
        if (m.sourceX.size() != n || m.sourceY.size() != n)
            fail("the map has " + std::to_string(m.sourceX.size()) + " source coordinates for " + std::to_string(n) +
                 " pixels");
        return;
    }
    if (m.block < 1 || m.block > exampleW || m.block > exampleH) fail("block size " + std::to_string(m.block) + " is invalid");
    if (m.canvasWidth < m.width || m.canvasHeight < m.height ||
        std::int64_t(m.canvasWidth) * m.canvasHeight > (std::int64_t(1) << 28))
        fail("canvas " + std::to_string(m.canvasWidth) + "x" + std::to_string(m.canvasHeight) + " is invalid");
    for (const BlockPlacement& p : m.blocks) {
        const bool ok = p.outX >= 0 && p.outY >= 0 && p.outX < m.canvasWidth && p.outY < m.canvasHeight &&
                        p.srcX >= 0 && p.srcY >= 0 && p.srcX < exampleW && p.srcY < exampleH &&
                        (m.wrapsOutput || (p.outX + m.block <= m.canvasWidth && p.outY + m.block <= m.canvasHeight)) &&
                        p.overlapLeft >= 0 && p.overlapRight >= 0 && p.overlapTop >= 0 && p.overlapBottom >= 0 &&
                        p.overlapLeft + p.overlapRight <= m.block && p.overlapTop + p.overlapBottom <= m.block &&
                        (p.boundary.empty() || p.boundary.size() == std::size_t(4) * m.block);
        if (!ok)
            fail("block placement at (" + std::to_string(p.outX) + ", " + std::to_string(p.outY) +
                 ") is inconsistent with the map");
    }
}

// Index in the example of output pixel i's source (per-pixel maps, checked: maps may come from files).
std::size_t sourcePixel(const SynthesisMap& m, std::size_t i) {
    const int sx = m.sourceX[i], sy = m.sourceY[i];
    if (sx < 0 || sy < 0 || sx >= m.exampleWidth || sy >= m.exampleHeight)
        throw Error("source (" + std::to_string(sx) + ", " + std::to_string(sy) + ") of output pixel (" +
                        std::to_string(i % std::size_t(m.width)) + ", " + std::to_string(i / std::size_t(m.width)) +
                        ") is outside the example",
                    {}, "map");
    return std::size_t(sy) * std::size_t(m.exampleWidth) + std::size_t(sx);
}

// Composes the whole recipe onto a canvas from `src`.
Canvas composeAll(const SynthesisMap& m, const PlanarSource& src, PrimaryMap* primary) {
    Canvas canvas(m.canvasWidth, m.canvasHeight, int(src.planes.size()));
    if (primary) {
        const std::size_t n = std::size_t(m.canvasWidth) * m.canvasHeight;
        primary->x.assign(n, 0);
        primary->y.assign(n, 0);
        primary->weight.assign(n, 0.0f);
    }
    for (const BlockPlacement& p : m.blocks) composeBlock(p, m.block, blockWeights(p, m.block, m.seam, m.feather), src, canvas, primary);
    return canvas;
}

// Copies the top-left width x height of every canvas plane into `out` planes.
template <class PlaneFn>
void crop(const Canvas& canvas, int width, int height, PlaneFn outPlane) {
    for (int c = 0; c < canvas.channels; ++c) {
        float* o = outPlane(c);
        for (int y = 0; y < height; ++y)
            for (int x = 0; x < width; ++x) o[std::size_t(y) * width + x] = canvas.at(c, x, y);
    }
}

}  // namespace

PlanarSource PlanarSource::of(const FeatureImage& f) {
    PlanarSource s{f.width, f.height, {}};
    for (int c = 0; c < f.channels; ++c) s.planes.push_back(f.plane(c));
    return s;
}

PlanarSource PlanarSource::of(const Ptm& p) {
    PlanarSource s{p.width(), p.height(), {}};
    for (int c = 0; c < p.planes(); ++c) s.planes.push_back(p.plane(c));
    return s;
}

void composeBlock(const BlockPlacement& p, int block, const std::vector<float>& weights, const PlanarSource& src,
                  Canvas& canvas, PrimaryMap* primary) {
    for (int r = 0; r < block; ++r)
        for (int c = 0; c < block; ++c) {
            const float w = weights[std::size_t(r) * block + c];
            if (w <= 0.0f) continue;
            const int cx = (p.outX + c) % canvas.width, cy = (p.outY + r) % canvas.height;
            const int sx = (p.srcX + c) % src.width, sy = (p.srcY + r) % src.height;
            for (int ch = 0; ch < canvas.channels; ++ch) {
                float& v = canvas.at(ch, cx, cy);
                const float s = src.at(ch, sx, sy);
                v = w >= 1.0f ? s : w * s + (1.0f - w) * v;
            }
            if (primary) {
                const std::size_t i = std::size_t(cy) * canvas.width + cx;
                // The old dominant source keeps (1 − w) of its weight; the new one has w.
                const float kept = (1.0f - w) * primary->weight[i];
                if (w >= kept) {
                    primary->x[i] = sx;
                    primary->y[i] = sy;
                    primary->weight[i] = w;
                } else {
                    primary->weight[i] = kept;
                }
            }
        }
}

Ptm composeMap(const SynthesisMap& m, const Ptm& example, const Exec& exec, SynthesisMap* pixels) {
    checkMap(m, example.width(), example.height());
    const Ptm canonical = canonicalSplit(example, exec);
    Ptm out(m.width, m.height, example.kind());
    out.attributes = example.attributes;
    PrimaryMap primary;
    const Canvas canvas = composeAll(m, PlanarSource::of(canonical), pixels ? &primary : nullptr);
    crop(canvas, m.width, m.height, [&](int c) { return out.plane(c); });
    if (pixels) {
        const std::size_t n = std::size_t(m.width) * m.height;
        pixels->sourceX.resize(n);
        pixels->sourceY.resize(n);
        pixels->weight.resize(n);
        for (int y = 0; y < m.height; ++y)
            for (int x = 0; x < m.width; ++x) {
                const std::size_t i = std::size_t(y) * m.width + x, j = std::size_t(y) * m.canvasWidth + x;
                pixels->sourceX[i] = primary.x[j];
                pixels->sourceY[i] = primary.y[j];
                pixels->weight[i] = primary.weight[j];
            }
    }
    return out;
}

}  // namespace detail

std::vector<float> applySynthesisMap(const SynthesisMap& m, std::span<const float> image, int width, int height,
                                     int channels, const Exec&) {
    if (channels < 1 || channels > 1024) throw Error("channel count must be in 1..1024, got " + std::to_string(channels), {}, "channels");
    if (width <= 0 || height <= 0 || image.size() != std::size_t(width) * height * channels)
        throw Error("image of " + std::to_string(image.size()) + " floats is not " + std::to_string(width) + "x" +
                        std::to_string(height) + "x" + std::to_string(channels),
                    {}, "image");
    detail::checkMap(m, width, height);
    std::vector<float> out(std::size_t(m.width) * m.height * channels);
    if (m.blocks.empty()) {
        for (std::size_t i = 0; i < std::size_t(m.width) * m.height; ++i) {
            const std::size_t s = detail::sourcePixel(m, i);
            for (int c = 0; c < channels; ++c) out[i * channels + c] = image[s * channels + c];
        }
        return out;
    }
    // De-interleave, compose with the recipe, re-interleave.
    FeatureImage planar(width, height, channels);
    for (std::size_t i = 0; i < std::size_t(width) * height; ++i)
        for (int c = 0; c < channels; ++c) planar.plane(c)[i] = image[i * channels + c];
    const detail::Canvas canvas = detail::composeAll(m, detail::PlanarSource::of(planar), nullptr);
    for (int y = 0; y < m.height; ++y)
        for (int x = 0; x < m.width; ++x)
            for (int c = 0; c < channels; ++c)
                out[(std::size_t(y) * m.width + x) * channels + c] = canvas.at(c, x, y);
    return out;
}

Ptm applySynthesisMap(const SynthesisMap& m, const Ptm& example, const Exec& exec) {
    if (!m.blocks.empty()) return detail::composeMap(m, example, exec, nullptr);
    // A per-pixel map: copy each pixel's source (the canonical split, as with a recipe).
    detail::checkMap(m, example.width(), example.height());
    const Ptm canonical = canonicalSplit(example, exec);
    Ptm out(m.width, m.height, example.kind());
    out.attributes = example.attributes;
    for (std::size_t i = 0; i < std::size_t(m.width) * m.height; ++i) {
        const std::size_t s = detail::sourcePixel(m, i);
        for (int c = 0; c < example.planes(); ++c) out.plane(c)[i] = canonical.plane(c)[s];
    }
    return out;
}

}  // namespace ptm
