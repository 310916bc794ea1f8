// SPDX-License-Identifier: Apache-2.0
// ptmkit albedo FILE -o a.png: a light-independent colour map (the "base colour" of engines).
#include "cli.hpp"
#include "file_plan.hpp"
#include "image_save.hpp"
#include "inputs.hpp"
#include "ptm/material.hpp"

namespace ptmkit {
namespace {

int runAlbedo(const Args& args) {
    args.expectPositionals(1, "one FILE");
    const std::string in = args.positionals()[0], out = args.require("out");
    const std::string method = args.get("method", "peak");
    if (method != "peak" && method != "mean" && method != "front")
        throw UsageError("--method: peak, mean or front, not '" + method + "'");
    const int depth = args.getInt("depth", 8);
    if (depth != 8 && depth != 16) throw UsageError("--depth: 8 or 16");
    FilePlan files;
    files.input(in, "FILE");
    files.output(out, "-o", kImageOutput);
    files.check();

    const ptm::Ptm p = loadPtm(in, args);
    const ptm::Exec exec = makeExec(args);
    const ptm::AlbedoMethod albedoMethod = method == "peak"   ? ptm::AlbedoMethod::Peak
                                           : method == "mean" ? ptm::AlbedoMethod::Mean
                                                              : ptm::AlbedoMethod::Front;
    FloatImage img{
        p.width(), p.height(), 3, ptm::albedoMap(p, albedoMethod, exec), {"R", "G", "B"}, {{"ptm:albedo", method}}};
    writeImage(out, img, depth);
    return 0;
}

Command makeAlbedoCommand() {
    return {"albedo",
            "light-independent colour (albedo) map of a PTM",
            "ptmkit albedo FILE -o OUT.png [--method peak|mean|front] [--depth 8|16]\n\n"
            "peak (default): each pixel lit along its own normal, i.e. the maximum of its luminance\n"
            "  polynomial: for a matte (Lambertian) pixel L = albedo·(n·l), so this is the albedo with\n"
            "  the shading of the relief removed. RGB PTMs evaluate every channel at the luminance normal.\n"
            "mean: the average over all light directions of the unit disk (a0/4 + a1/4 + a5 per polynomial).\n"
            "front: relit by a light at (0,0,1) (keeps the relief's shading).\n"
            "Values are clamped to [0,1].",
            {{"out", true, "output image", "OUT", 'o'},
             {"method", true, "peak (default), mean or front", "METHOD"},
             {"depth", true, "PNG/PPM bits per sample: 8 (default) or 16", "BITS"}},
            runAlbedo};
}

}  // namespace

PTMKIT_COMMAND(makeAlbedoCommand)

}  // namespace ptmkit
