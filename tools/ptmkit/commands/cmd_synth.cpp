// SPDX-License-Identifier: Apache-2.0
// ptmkit synth EXAMPLE --size WxH --block B ... -o OUT [--map MAP]: reflectance texture synthesis.
#include <cstdio>
#include <string>

#include "cli.hpp"
#include "file_plan.hpp"
#include "image_save.hpp"
#include "inputs.hpp"
#include "material_files.hpp"
#include "ptm/error.hpp"
#include "ptm/format.hpp"
#include "ptm/rti.hpp"
#include "ptm/synth.hpp"

namespace ptmkit {
namespace {

template <class E>
E choice(const Args& args, const std::string& name, E fallback,
         std::initializer_list<std::pair<const char*, E>> values) {
    const auto v = args.get(name);
    if (!v) return fallback;
    std::string allowed;
    for (const auto& [text, e] : values) {
        if (*v == text) return e;
        allowed += (allowed.empty() ? "" : ", ") + std::string(text);
    }
    throw UsageError("--" + name + ": expected one of " + allowed + ", not '" + *v + "'");
}

std::uint64_t parseSeed(const Args& args) {
    const auto v = args.get("seed");
    if (!v) return 0;
    std::size_t used = 0;
    unsigned long long s = 0;
    try {
        s = std::stoull(*v, &used);
    } catch (const std::exception&) {
        used = 0;
    }
    if (used != v->size() || v->empty() || (*v)[0] == '-')
        throw UsageError("--seed: expected a non-negative integer, not '" + *v + "'");
    return s;
}

// The core's names of the synthesis parameters (ptm::Error::field) as the options spell them.
std::string optionFor(const std::string& field) {
    static const std::pair<const char*, const char*> names[] = {
        {"block", "--block"},         {"overlap", "--overlap"}, {"size", "--size"},
        {"tolerance", "--tolerance"}, {"feather", "--feather"}, {"colourWeight", "--colour-weight"}};
    for (const auto& [core, option] : names)
        if (field == core) return option;
    return field;
}

void printStats(const std::string& out, int w, int h, int exampleW, int exampleH, const ptm::SynthesisStats& s) {
    std::printf("%s: %dx%d from %dx%d, %d blocks, %.2f s, mean candidate set %.1f\n", out.c_str(), w, h, exampleW,
                exampleH, s.blocks, s.seconds, s.meanAccepted);
    if (!s.rejectedAtLevel.empty()) {
        std::printf("fast search: rejected by the spectral bound %.2f%%, by 1/2/4 boxes:",
                    100 * s.rejectedBySpectralBound);
        for (double f : s.rejectedAtLevel) std::printf(" %.2f%%", 100 * f);
        std::printf(", by partial distance %.2f%%, measured %.2f%%\n", 100 * s.rejectedByPartialDistance,
                    100 * s.fullDistanceFraction);
    }
}

void saveMap(const std::string& path, const ptm::SynthesisMap& m) {
    FloatImage img{m.width,
                   m.height,
                   3,
                   std::vector<float>(std::size_t(m.width) * m.height * 3),
                   {"source.x", "source.y", "weight"},
                   {}};
    for (std::size_t i = 0; i < std::size_t(m.width) * m.height; ++i) {
        img.pixels[3 * i] = float(m.sourceX[i]);
        img.pixels[3 * i + 1] = float(m.sourceY[i]);
        img.pixels[3 * i + 2] = m.weight[i];
    }
    img.attributes["ptm:synth.example"] = std::to_string(m.exampleWidth) + "x" + std::to_string(m.exampleHeight);
    writeImage(path, img);
}

// The engine's range checks, as usage errors that name the option.
void validateParams(int exampleWidth, int exampleHeight, std::pair<int, int> size, const ptm::SynthesisParams& p) {
    try {
        ptm::validateSynthesisParams(exampleWidth, exampleHeight, size.first, size.second, p);
    } catch (const ptm::Error& e) {
        throw UsageError(optionFor(e.field()) + ": " + e.reason());
    }
}

int runSynth(const Args& args) {
    args.expectPositionals(1, "one example FILE");
    const std::string in = args.positionals()[0], out = args.require("out");
    const auto size = args.getSize("size");
    if (!size) throw UsageError("--size WxH is required");
    // An HSH example synthesizes an .rti, a PTM example a PTM.
    const bool hshExample = isHshInput(in);
    if (hshExample && fileExtension(out) != "rti")
        throw UsageError("an HSH example synthesizes an .rti: name the output *.rti");
    if (!hshExample && fileExtension(out) == "rti")
        throw UsageError("a PTM example synthesizes a PTM: .rti outputs need an .rti example");
    if (hshExample && (args.has("basis") || args.has("space") || args.has("colour-weight")))
        throw UsageError(
            "--basis, --space and --colour-weight apply to PTM examples; an .rti is compared in its own HSH basis");
    FilePlan files;
    files.input(in, "example");
    files.output(out, "-o", hshExample ? kRtiOutput : kPtmOutput);
    if (const auto m = args.get("map")) files.output(*m, "--map", kFloatImageOutput);
    if (const auto m = args.get("material")) {
        if (hshExample) throw UsageError("--material: a PTM example only (the material is made from a PTM)");
        files.output(*m, "--material", kMaterialOutput);
    }
    files.check();

    ptm::SynthesisParams p;
    p.block = args.getInt("block", p.block);
    p.overlap = args.getInt("overlap", p.overlap);
    p.tolerance = args.getDouble("tolerance", p.tolerance);
    p.seam = choice(args, "seam", p.seam, {{"cut", ptm::SeamMode::Cut}, {"blend", ptm::SeamMode::Blend}});
    p.feather = args.getInt("feather", p.feather);
    p.tileable = args.has("tile");
    p.wrapExample = args.has("wrap-example");
    p.seed = parseSeed(args);
    p.features.basis =
        choice(args, "basis", p.features.basis, {{"disk", ptm::Basis::Disk}, {"legendre", ptm::Basis::Legendre}});
    p.features.space = choice(args, "space", p.features.space,
                              {{"orthonormal", ptm::FeatureSpace::Orthonormal},
                               {"appearance", ptm::FeatureSpace::Appearance},
                               {"raw", ptm::FeatureSpace::Raw}});
    p.features.colourWeight = args.getDouble("colour-weight", p.features.colourWeight);
    p.search = choice(args, "search", p.search, {{"fast", ptm::SearchMode::Fast}, {"brute", ptm::SearchMode::Brute}});
    p.preventVerbatim = !args.has("allow-verbatim");

    if (hshExample) {
        // HSH: the coefficients are the features (an orthonormal basis already).
        const ptm::Rti example = loadRti(in, args);
        validateParams(example.width, example.height, *size, p);
        ptm::RtiSynthesisResult r;
        {
            Progress bar("synthesizing", args.quiet());
            p.exec = makeExec(args, &bar);
            r = ptm::synthesize(example, size->first, size->second, p);
        }
        ptm::writeRti(out, r.rti);
        if (const auto m = args.get("map")) saveMap(*m, r.map);
        if (!args.quiet()) printStats(out, size->first, size->second, example.width, example.height, r.stats);
        return 0;
    }
    const ptm::Ptm example = loadPtm(in, args);
    validateParams(example.width(), example.height(), *size, p);
    ptm::SynthesisResult r;
    {
        Progress bar("synthesizing", args.quiet());
        p.exec = makeExec(args, &bar);
        r = ptm::synthesize(example, size->first, size->second, p);
    }
    savePtm(out, r.ptm);
    if (const auto m = args.get("map")) saveMap(*m, r.map);
    if (const auto m = args.get("material")) materialToFiles(out, r.ptm, *m, args);
    if (!args.quiet()) printStats(out, size->first, size->second, example.width(), example.height(), r.stats);
    return 0;
}

Command makeSynthCommand() {
    return {
        "synth",
        "synthesize a larger or tileable PTM from an example (block quilting of reflectance functions)",
        "ptmkit synth EXAMPLE --size WxH -o OUT.ptm [--block B] [--overlap O] [--tolerance E] [--seam cut|blend]\n"
        "             [--feather F] [--tile] [--seed S] [--basis legendre|disk] [--search fast|brute] [--map MAP.exr]\n"
        "             [--material OUT.gltf|OUT.glb]\n"
        "ptmkit synth EXAMPLE.rti --size WxH -o OUT.rti [the same options but --basis/--space/--colour-weight]\n\n"
        "Quilts B x B blocks of the example in raster order, comparing pixels as functions in an orthonormal\n"
        "basis, picking at random among candidates within (1+E) of the best overlap error, and joining them\n"
        "along minimum-error cuts. The same seed gives the same output on any thread count; --search brute\n"
        "(the reference) picks exactly what fast picks. --map writes, per output pixel, the example pixel\n"
        "it came from (channels source.x, source.y, weight): `ptmkit apply-map` applies it to other maps.\n"
        "An HSH .rti example is quilted in its own (orthonormal) HSH coefficients into an .rti.\n"
        "See docs/synthesis.md.",
        {{"out", true, "output PTM (.ptm, or a coefficient image .exr/.tif), or .rti for an .rti example", "OUT", 'o'},
         {"size", true, "output size", "WxH"},
         {"block", true, "block size in pixels (default 32)", "B"},
         {"overlap", true, "overlap in pixels (default block/6)", "O"},
         {"tolerance", true, "accept candidates within (1+E) of the best (default 0.1)", "E"},
         {"seam", true, "cut (minimum-error boundary, default) or blend", "cut|blend"},
         {"feather", true, "soften cut seams over F pixels (default 0)", "F"},
         {"tile", false, "make the output tileable (it wraps around)"},
         {"wrap-example", false, "let candidate blocks wrap around the example's edges"},
         {"seed", true, "random seed (default 0)", "S"},
         {"basis", true, "orthonormal basis: legendre (the paper's square, default) or disk", "disk|legendre"},
         {"space", true, "orthonormal (default), appearance (RGB·L) or raw (comparison only)", "SPACE"},
         {"colour-weight", true, "weight of colour against the function (default 1)", "W"},
         {"search", true, "fast (exact, default) or brute (reference)", "fast|brute"},
         {"allow-verbatim", false, "do not exclude continuations of a neighbour's source (verbatim runs)"},
         {"map", true, "also write the source-coordinate map (.exr/.pfm/.tif)", "MAP"},
         {"material", true, "also write the output's PBR material (.gltf/.glb, as ptmkit material)", "OUT.gltf"}},
        runSynth};
}

}  // namespace

PTMKIT_COMMAND(makeSynthCommand)

}  // namespace ptmkit
