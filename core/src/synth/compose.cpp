// SPDX-License-Identifier: Apache-2.0
#include "synth/compose.hpp"

#include <algorithm>
#include <string>

#include "parallel/parallel.hpp"
#include "ptm/error.hpp"
#include "synth/compose_kernels.hpp"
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
    if (m.block < 1 || m.block > exampleW || m.block > exampleH)
        fail("block size " + std::to_string(m.block) + " is invalid");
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

// Composes the whole recipe onto a canvas from `src`. Channels are independent, so they are
// composed in parallel, each over every block in order; the primary map is one more task.
Canvas composeAll(const SynthesisMap& m, const PlanarSource& src, PrimaryMap* primary, const Exec& exec) {
    const int channels = int(src.planes.size());
    Canvas canvas(m.canvasWidth, m.canvasHeight, channels);
    if (primary) {
        const std::size_t n = std::size_t(m.canvasWidth) * m.canvasHeight;
        primary->x.resize(n);  // fresh plane memory: already zero
        primary->y.resize(n);
        primary->weight.resize(n);
    }
    std::vector<std::vector<float>> weights(m.blocks.size());
    parallelFor(std::int64_t(m.blocks.size()), 16, Exec{exec.threads, {}}, [&](std::int64_t b0, std::int64_t b1) {
        for (std::int64_t b = b0; b < b1; ++b)
            weights[std::size_t(b)] = blockWeights(m.blocks[std::size_t(b)], m.block, m.seam, m.feather);
    });
    parallelFor(channels + (primary ? 1 : 0), 1, Exec{exec.threads, {}}, [&](std::int64_t t0, std::int64_t t1) {
        for (std::int64_t t = t0; t < t1; ++t) {
            const bool primaryTask = t == channels;
            for (std::size_t b = 0; b < m.blocks.size(); ++b)
                composeBlock(m.blocks[b], m.block, weights[b], src, canvas, primaryTask ? primary : nullptr,
                             primaryTask ? 0 : int(t), primaryTask ? 0 : int(t) + 1);
        }
    });
    return canvas;
}

// Copies the top-left width x height of every canvas plane into `out` planes (never wraps:
// the canvas is at least the output's size).
template <class PlaneFn>
void crop(const Canvas& canvas, int width, int height, PlaneFn outPlane) {
    for (int c = 0; c < canvas.channels; ++c) {
        float* o = outPlane(c);
        const float* plane = canvas.data.data() + canvas.planeOffset(c);
        for (int y = 0; y < height; ++y)
            std::copy_n(plane + std::size_t(y) * canvas.width, width, o + std::size_t(y) * width);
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
                  Canvas& canvas, PrimaryMap* primary, int channelBegin, int channelEnd) {
    if (channelEnd < 0) channelEnd = canvas.channels;
    const ComposeKernels& kernels = composeKernels();
    for (int r = 0; r < block; ++r) {
        const int cy = (p.outY + r) % canvas.height, sy = (p.srcY + r) % src.height;
        const float* w = weights.data() + std::size_t(r) * block;
        // The row in runs along which neither the canvas nor the source wraps (one run unless
        // the block crosses an edge): the wrapping index is computed once per run, not per pixel.
        for (int c0 = 0; c0 < block;) {
            const int cx = (p.outX + c0) % canvas.width, sx = (p.srcX + c0) % src.width;
            const int run = std::min({block - c0, canvas.width - cx, src.width - sx});
            for (int ch = channelBegin; ch < channelEnd; ++ch) {
                float* v = &canvas.at(ch, cx, cy);
                const float* s = src.planes[std::size_t(ch)] + std::size_t(sy) * src.width + sx;
                kernels.blendRun(w + c0, s, v, run);
            }
            if (primary)
                for (int k = 0; k < run; ++k) {
                    const float wk = w[c0 + k];
                    if (wk <= 0.0f) continue;
                    const std::size_t i = std::size_t(cy) * canvas.width + cx + k;
                    // The old dominant source keeps (1 − w) of its weight; the new one has w.
                    const float kept = (1.0f - wk) * primary->weight[i];
                    if (wk >= kept) {
                        primary->x[i] = sx + k;
                        primary->y[i] = sy;
                        primary->weight[i] = wk;
                    } else {
                        primary->weight[i] = kept;
                    }
                }
            c0 += run;
        }
    }
}

void composePlanes(const SynthesisMap& m, const PlanarSource& src, const std::vector<float*>& out, const Exec& exec,
                   SynthesisMap* pixels) {
    checkMap(m, src.width, src.height);
    PrimaryMap primary;
    const Canvas canvas = composeAll(m, src, pixels ? &primary : nullptr, exec);
    crop(canvas, m.width, m.height, [&](int c) { return out[std::size_t(c)]; });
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
}

Ptm composeMap(const SynthesisMap& m, const Ptm& example, const Exec& exec, SynthesisMap* pixels) {
    checkMap(m, example.width(), example.height());
    const Ptm canonical = canonicalSplit(example, exec);
    Ptm out(m.width, m.height, example.kind());
    out.attributes = example.attributes;
    std::vector<float*> planes;
    for (int c = 0; c < out.planes(); ++c) planes.push_back(out.plane(c));
    composePlanes(m, PlanarSource::of(canonical), planes, exec, pixels);
    // Composed (and blended) in the canonical split, handed out in the bounded one (basis.hpp).
    return boundedSplit(std::move(out), exec);
}

}  // namespace detail

std::vector<float> applySynthesisMap(const SynthesisMap& m, std::span<const float> image, int width, int height,
                                     int channels, const Exec& exec) {
    if (channels < 1 || channels > 1024)
        throw Error("channel count must be in 1..1024, got " + std::to_string(channels), {}, "channels");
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
    const detail::Canvas canvas = detail::composeAll(m, detail::PlanarSource::of(planar), nullptr, exec);
    for (int y = 0; y < m.height; ++y)
        for (int x = 0; x < m.width; ++x)
            for (int c = 0; c < channels; ++c) out[(std::size_t(y) * m.width + x) * channels + c] = canvas.at(c, x, y);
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
    return boundedSplit(std::move(out), exec);
}

}  // namespace ptm
