// SPDX-License-Identifier: Apache-2.0
// Synthesis quality report: does quilting the reflectance *functions* keep the texture right
// under every light? Prints a table comparing
//   (a) the orthonormal disk basis (default)      (d) the paper's square Legendre basis
//   (b) raw PTM coefficients                       (e) (a) without the verbatim-copy rule
//   (c) RGB quilting of one relit image, shown under other lights (a baked-in texture)
//   (f) the per-channel appearance space RGB_c·L
// For 8 light directions, example and result are relit; then, in relit RGB (per pixel squared
// difference, mean over a PxP patch):
//   coherence    = each output patch's distance to its nearest example patch (mean, 95th pct),
//   completeness = each example patch's distance to its nearest output patch (mean),
// and from the source map: the largest region copied verbatim from one source offset (fraction
// of the output) and the fraction of example pixels used. Nearest neighbours are found by the
// exact fast search of the synthesizer. Uses a crop of tablet1.ptm when the shared data is
// present, else the synthetic bumpy PTM. With the shared vase.rti, a second table does the same
// for an HSH example: quilting its HSH functions against quilting one baked relit image.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <string>

#include "ptm_test/synthetic.hpp"
#include "ptm/format.hpp"
#include "ptm/relight.hpp"
#include "ptm/rti.hpp"
#include "ptm/simd.hpp"
#include "ptm/synth.hpp"
#include "search/search.hpp"
#include "synth_common.hpp"

namespace {

using ptm::bench::dataFile;
constexpr int kPatch = 8, kStride = 6;

std::vector<ptm::Vec3> lights() {
    std::vector<ptm::Vec3> l;
    const double elevation = 40.0 * std::numbers::pi / 180.0;
    for (int k = 0; k < 8; ++k) {
        const double az = 2.0 * std::numbers::pi * k / 8;
        l.push_back({float(std::cos(elevation) * std::cos(az)), float(std::cos(elevation) * std::sin(az)),
                     float(std::sin(elevation))});
    }
    return l;
}

// Relit RGB (interleaved) as a planar 3-channel feature image.
ptm::FeatureImage planarRgb(const std::vector<float>& rgb, int w, int h) {
    ptm::FeatureImage f(w, h, 3);
    for (std::size_t i = 0; i < std::size_t(w) * h; ++i)
        for (int c = 0; c < 3; ++c) f.plane(c)[i] = rgb[3 * i + c];
    return f;
}
ptm::FeatureImage relitPlanar(const ptm::Ptm& p, ptm::Vec3 light) {
    return planarRgb(ptm::relightFloat(p, light), p.width(), p.height());
}
ptm::FeatureImage relitPlanar(const ptm::Rti& r, ptm::Vec3 light) {
    return planarRgb(ptm::relightFloat(r, light), r.width, r.height);
}

// Per-pixel nearest-patch distances of patches of `from` (on a grid) among all patches of `in`.
std::vector<double> nearestDistances(const ptm::FeatureImage& from, const ptm::FeatureImage& in) {
    const ptm::detail::SearchSource src(in, kPatch, {});
    std::vector<double> out;
    for (int y = 0; y + kPatch <= from.height; y += kStride)
        for (int x = 0; x + kPatch <= from.width; x += kStride) {
            ptm::detail::SearchQuery q;
            q.rects = {{0, 0, kPatch, kPatch}};
            std::vector<float> t(std::size_t(kPatch) * kPatch * 3);
            for (int c = 0; c < 3; ++c)
                for (int yy = 0; yy < kPatch; ++yy)
                    for (int xx = 0; xx < kPatch; ++xx)
                        t[std::size_t(c) * kPatch * kPatch + yy * kPatch + xx] =
                            from.plane(c)[std::size_t(y + yy) * from.width + x + xx];
            q.target.push_back(std::move(t));
            ptm::detail::SearchStats stats;
            out.push_back(ptm::detail::searchFast(src, q, {}, stats).best / double(kPatch * kPatch));
        }
    return out;
}

// Largest 4-connected region of output pixels sharing one source offset, as a fraction.
double largestVerbatimRegion(const ptm::SynthesisMap& m) {
    const int w = m.width, h = m.height;
    std::vector<int> label(std::size_t(w) * h, -1);
    auto offset = [&](std::size_t i) {
        return std::pair<int, int>(m.sourceX[i] - int(i % w), m.sourceY[i] - int(i / w));
    };
    std::size_t best = 0;
    std::vector<std::size_t> stack;
    for (std::size_t s = 0; s < label.size(); ++s) {
        if (label[s] >= 0) continue;
        label[s] = int(s);
        stack = {s};
        std::size_t size = 0;
        const auto o = offset(s);
        while (!stack.empty()) {
            const std::size_t i = stack.back();
            stack.pop_back();
            ++size;
            const int x = int(i % w), y = int(i / w);
            const int nx[4] = {x - 1, x + 1, x, x}, ny[4] = {y, y, y - 1, y + 1};
            for (int k = 0; k < 4; ++k) {
                if (nx[k] < 0 || ny[k] < 0 || nx[k] >= w || ny[k] >= h) continue;
                const std::size_t j = std::size_t(ny[k]) * w + nx[k];
                if (label[j] < 0 && offset(j) == o) label[j] = int(s), stack.push_back(j);
            }
        }
        best = std::max(best, size);
    }
    return double(best) / double(label.size());
}

double exampleUsed(const ptm::SynthesisMap& m) {
    std::vector<char> used(std::size_t(m.exampleWidth) * m.exampleHeight, 0);
    for (std::size_t i = 0; i < m.sourceX.size(); ++i)
        used[std::size_t(m.sourceY[i]) * m.exampleWidth + m.sourceX[i]] = 1;
    return double(std::count(used.begin(), used.end(), 1)) / double(used.size());
}

struct Row {
    std::string name;
    double cohMean = 0, cohP95 = 0, complMean = 0, verbatim = 0, used = 0, seconds = 0;
};

template <class Image>
Row evaluate(const std::string& name, const Image& example, const Image& result, const ptm::SynthesisMap& map,
             double seconds) {
    Row r{name};
    std::vector<double> all;
    double compl_ = 0;
    for (const ptm::Vec3& l : lights()) {
        const ptm::FeatureImage ex = relitPlanar(example, l), out = relitPlanar(result, l);
        const std::vector<double> coh = nearestDistances(out, ex);
        all.insert(all.end(), coh.begin(), coh.end());
        const std::vector<double> cmp = nearestDistances(ex, out);
        for (double d : cmp) compl_ += d / double(cmp.size());
    }
    for (double d : all) r.cohMean += d / double(all.size());
    std::sort(all.begin(), all.end());
    r.cohP95 = all[std::size_t(0.95 * double(all.size() - 1))];
    r.complMean = compl_ / double(lights().size());
    r.verbatim = largestVerbatimRegion(map);
    r.used = exampleUsed(map);
    r.seconds = seconds;
    return r;
}

void printRows(const std::vector<Row>& rows) {
    std::printf("\n%-32s %10s %10s %10s %10s %10s %8s\n", "method", "coh mean", "coh p95", "compl", "verbatim", "used",
                "time s");
    for (const Row& r : rows)
        std::printf("%-32s %10.5f %10.5f %10.5f %9.1f%% %9.1f%% %8.2f\n", r.name.c_str(), r.cohMean, r.cohP95,
                    r.complMean, 100 * r.verbatim, 100 * r.used, r.seconds);
}

// The HSH table: a 128x128 crop through the vase's frieze, (a) quilted in its HSH coefficients,
// (c) quilted as one baked relit image with the HSH carried along by the map.
void hshTable(const std::string& path, int outSize, const ptm::SynthesisParams& base) {
    const ptm::Rti full = ptm::readRti(path);
    ptm::Rti example = full;
    example.width = example.height = 128;
    example.coeffs.assign(std::size_t(128) * 128 * 27, 0.0f);
    const int channels = full.bands * full.terms;
    for (int c = 0; c < channels; ++c)
        for (int y = 0; y < 128; ++y)
            for (int x = 0; x < 128; ++x)
                example.coeffs[std::size_t(c) * 128 * 128 + std::size_t(y) * 128 + x] =
                    full.coeffs[std::size_t(c) * full.pixelCount() + std::size_t(y + 170) * full.width +
                                std::size_t(x + 96)];
    std::printf("\nHSH example: vase.rti crop 128x128 at (96,170), %d channels; same output, parameters and lights\n",
                channels);
    std::vector<Row> rows;
    const ptm::RtiSynthesisResult a = ptm::synthesize(example, outSize, outSize, base);
    rows.push_back(evaluate("(a) HSH coefficients", example, a.rti, a.map, a.stats.seconds));
    const ptm::Vec3 baked = ptm::normalized({-0.5f, 0.5f, 0.7f});
    const std::vector<float> rgb = ptm::relightFloat(example, baked);
    ptm::Ptm image(128, 128, ptm::PtmFormat::Lrgb);
    for (std::size_t i = 0; i < image.pixelCount(); ++i) {
        image.plane(5)[i] = 1.0f;
        for (int c = 0; c < 3; ++c) image.plane(6 + c)[i] = rgb[3 * i + c];
    }
    const ptm::SynthesisResult r = ptm::synthesize(image, outSize, outSize, base);
    std::vector<float> interleaved(example.pixelCount() * std::size_t(channels));
    for (std::size_t i = 0; i < example.pixelCount(); ++i)
        for (int c = 0; c < channels; ++c)
            interleaved[i * channels + c] = example.coeffs[std::size_t(c) * example.pixelCount() + i];
    const std::vector<float> out = ptm::applySynthesisMap(r.map, interleaved, 128, 128, channels);
    ptm::Rti carried = example;
    carried.width = carried.height = outSize;
    carried.coeffs.assign(std::size_t(outSize) * outSize * channels, 0.0f);
    for (std::size_t i = 0; i < carried.pixelCount(); ++i)
        for (int c = 0; c < channels; ++c)
            carried.coeffs[std::size_t(c) * carried.pixelCount() + i] = out[i * channels + c];
    rows.push_back(evaluate("(c) RGB quilting, baked light", example, carried, r.map, r.stats.seconds));
    printRows(rows);
}

}  // namespace

int main(int argc, char** argv) {
    std::printf("simd: %s\n", ptm::simdSummary().c_str());
    const int outSize = argc > 1 ? std::atoi(argv[1]) : 192;
    const std::string tablet = dataFile("ptm/tablet1.ptm");
    ptm::Ptm example;
    std::string source;
    if (!tablet.empty()) {
        example = ptm::bench::crop(ptm::readPtm(tablet), 192, 192, 128, 128);
        source = "tablet1.ptm crop 128x128 at (192,192)";
    } else {
        example = ::ptm::test::bumpyPtm(128, 128, 4);
        source = "synthetic bumpy PTM 128x128";
    }
    ptm::SynthesisParams base;
    base.block = 24;
    base.overlap = 4;
    base.seed = 1;
    std::printf("example: %s; output %dx%d, B=%d, O=%d, eps=%.2f; %zu lights at 40 deg elevation; patches %dx%d\n",
                source.c_str(), outSize, outSize, base.block, base.overlap, base.tolerance, lights().size(), kPatch,
                kPatch);

    std::vector<Row> rows;
    auto run = [&](const std::string& name, const ptm::SynthesisParams& p) {
        const ptm::SynthesisResult r = ptm::synthesize(example, outSize, outSize, p);
        rows.push_back(evaluate(name, ptm::canonicalSplit(example), r.ptm, r.map, r.stats.seconds));
    };
    run("(a) orthonormal, disk", base);
    {
        ptm::SynthesisParams p = base;
        p.features.basis = ptm::Basis::Legendre;
        run("(d) orthonormal, Legendre", p);
        p = base;
        p.features.space = ptm::FeatureSpace::Raw;
        run("(b) raw coefficients", p);
        p = base;
        p.features.space = ptm::FeatureSpace::Appearance;
        run("(f) appearance RGB_c*L", p);
        p = base;
        p.preventVerbatim = false;
        run("(e) (a) without verbatim rule", p);
    }
    {
        // (c) A conventional texture: quilt the RGB of one relit image (light from the upper left),
        // then carry the PTM along with that map and show it under every light.
        const ptm::Vec3 baked = ptm::normalized({-0.5f, 0.5f, 0.7f});
        const std::vector<float> rgb = ptm::relightFloat(example, baked);
        ptm::Ptm image(example.width(), example.height(), ptm::PtmFormat::Lrgb);
        for (std::size_t i = 0; i < image.pixelCount(); ++i) {
            image.plane(5)[i] = 1.0f;  // L ≡ 1: the features are the colour alone
            for (int c = 0; c < 3; ++c) image.plane(6 + c)[i] = rgb[3 * i + c];
        }
        const ptm::SynthesisResult r = ptm::synthesize(image, outSize, outSize, base);
        const ptm::Ptm carried = ptm::applySynthesisMap(r.map, example);
        rows.push_back(
            evaluate("(c) RGB quilting, baked light", ptm::canonicalSplit(example), carried, r.map, r.stats.seconds));
    }

    printRows(rows);
    if (const std::string vase = dataFile("rti/vase.rti"); !vase.empty()) hshTable(vase, outSize, base);
    std::printf(
        "\ncoh/compl: mean squared RGB difference per pixel (0..1 units) to the nearest patch, over all lights;\n"
        "lower is better. verbatim: largest region copied from one source offset (lower = more varied).\n");
    return 0;
}
