// SPDX-License-Identifier: Apache-2.0
// ptmkit height FILE -o OUT.pfm|.exr|.tif|.png|.ply [--mask M] [--tile] [--robust] [--step N]:
// the relief integrated from the file's normals (ptm/height.hpp).
#include "cli.hpp"
#include "file_plan.hpp"
#include "image_save.hpp"
#include "inputs.hpp"
#include "material_files.hpp"
#include "ptm/file_io.hpp"
#include "ptm/height.hpp"
#include "ptm/relight.hpp"
#include "ptm/rti.hpp"

namespace ptmkit {
namespace {

const OutputKind kHeightOutput{{"pfm", "exr", "tif", "tiff", "png", "ply"}};

int runHeight(const Args& args) {
    args.expectPositionals(1, "one FILE");
    const std::string in = args.positionals()[0], out = args.require("out");
    const int step = args.getInt("step", 1);
    if (step < 1) throw UsageError("--step: a positive number of pixels");
    FilePlan files;
    files.input(in, "FILE");
    if (const auto mask = args.get("mask")) files.input(*mask, "--mask");
    files.output(out, "-o", kHeightOutput);
    files.check();

    Progress progress("height", args.quiet());
    const ptm::Exec exec = makeExec(args, &progress);
    int w = 0, h = 0;
    std::vector<float> normals;
    if (inputTypeFor(in) == InputType::Rti) {
        const ptm::Rti r = ptm::readRti(in);
        w = r.width, h = r.height, normals = ptm::rtiNormals(r, exec);
    } else {
        const ptm::Ptm p = loadPtm(in, args);
        w = p.width(), h = p.height(), normals = ptm::computeNormals(p, exec);
    }
    std::vector<std::uint8_t> mask;
    if (const auto m = args.get("mask")) mask = loadMask(*m, w, h);
    ptm::HeightParams params;
    params.periodic = args.has("tile") && tileableOrSay(in, w, h, normals);
    params.robust = args.has("robust");
    params.mask = mask;
    const std::vector<float> heights = ptm::integrateNormals(w, h, normals, params, exec);
    progress.done();

    const std::string ext = fileExtension(out);
    if (ext == "ply") {
        ptm::writeFileAtomically(out, ptm::encodeHeightPly(w, h, heights, step, mask));
    } else if (ext == "png") {
        ptm::writeFileAtomically(out, heightPng(w, h, heights));
    } else {
        writeImage(out, FloatImage{w, h, 1, heights, {"Z"}, {{"ptm:height", "pixels"}}});
    }
    return 0;
}

Command makeHeightCommand() {
    return {"height",
            "relief (height map or PLY mesh) integrated from the normals of a PTM or HSH .rti",
            "ptmkit height FILE -o OUT.pfm|.exr|.tif|.png|.ply [--mask M] [--tile] [--robust] [--step N]\n\n"
            "Least-squares integration of the file's normals (ptmkit normals) with the image's borders as real\n"
            "borders; heights in pixel units, zero mean. --tile integrates a tileable texture periodically\n"
            "(an input that does not tile is said so and integrated without it). --mask M (an image the\n"
            "size of FILE, nonzero = use) leaves pixels out; --robust down-weights normals that disagree with\n"
            "their neighbours (shadows, highlights). PFM/EXR/TIFF hold the heights; PNG is 16-bit, normalised,\n"
            "with its range in tEXt (ptm:height_min, ptm:height_max); PLY is a binary triangle mesh, one\n"
            "vertex every --step pixels (default 1).",
            {{"out", true, "output file", "OUT", 'o'},
             {"mask", true, "mask image: nonzero pixels are used", "M"},
             {"tile", false, "the texture tiles: periodic integration"},
             {"robust", false, "robust (IRLS) integration against outlier normals"},
             {"step", true, "PLY: pixels between vertices (default 1)", "N"}},
            runHeight};
}

}  // namespace

PTMKIT_COMMAND(makeHeightCommand)

}  // namespace ptmkit
