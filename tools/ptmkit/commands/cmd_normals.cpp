// SPDX-License-Identifier: Apache-2.0
// ptmkit normals FILE -o n.png|.exr [--convention gl|dx]: a tangent-space normal map for engines.
#include "cli.hpp"
#include "file_plan.hpp"
#include "image_save.hpp"
#include "inputs.hpp"
#include "reflectance.hpp"
#include "ptm/relight.hpp"
#include "ptm/rti.hpp"

namespace ptmkit {
namespace {

int runNormals(const Args& args) {
    args.expectPositionals(1, "one FILE");
    const std::string in = args.positionals()[0], out = args.require("out");
    const std::string convention = args.get("convention", "gl");
    if (convention != "gl" && convention != "dx")
        throw UsageError("--convention: 'gl' or 'dx', not '" + convention + "'");
    FilePlan files;
    files.input(in, "FILE");
    files.output(out, "-o", kImageOutput);
    files.check();
    const ImageType type = imageTypeFor(out);
    const int depth = args.getInt("depth", 16);
    if (depth != 8 && depth != 16) throw UsageError("--depth: 8 or 16");

    FloatImage img;
    if (inputTypeFor(in) == InputType::Web && !isHshInput(in)) {
        // A web RTI that is neither PTM nor HSH (sh, the PCA bases): its normals as OpenLIME estimates them.
        const ptm::Reflectance r = loadReflectance(in, args);
        img = FloatImage{r.width(), r.height(), 3, r.normals(makeExec(args)), {"R", "G", "B"}, {}};
    } else if (isHshInput(in)) {
        const ptm::Rti r = loadRti(in, args);
        img = FloatImage{r.width, r.height, 3, ptm::rtiNormals(r, makeExec(args)), {"R", "G", "B"}, {}};
    } else {
        const ptm::Ptm p = loadPtm(in, args);
        img = FloatImage{p.width(), p.height(), 3, ptm::computeNormals(p, makeExec(args)), {"R", "G", "B"}, {}};
    }
    // The core's y axis points up the image (OpenGL's tangent space); DirectX's points down.
    const bool flipY = convention == "dx";
    const bool encode = !isFloatType(type);  // integer images hold (n + 1) / 2
    for (std::size_t i = 0; i < img.pixels.size(); i += 3)
        for (int c = 0; c < 3; ++c) {
            float v = img.pixels[i + c];
            if (c == 1 && flipY) v = -v;
            img.pixels[i + c] = encode ? (v + 1.0f) * 0.5f : v;
        }
    img.attributes["ptm:normals"] = std::string("tangent space, ") + (encode ? "(n+1)/2" : "n in [-1,1]") + ", " +
                                    (flipY ? "DirectX (y down)" : "OpenGL (y up)");
    writeImage(out, img, depth);
    return 0;
}

Command makeNormalsCommand() {
    return {"normals",
            "tangent-space normal map of a PTM or HSH .rti (16-bit PNG or float EXR)",
            "ptmkit normals FILE -o OUT.png|.exr|.tif [--convention gl|dx] [--depth 8|16]\n\n"
            "Normals from the maximum of each pixel's luminance polynomial (an HSH .rti: the least-squares\n"
            "Lambertian normal of its function over the hemisphere). PNG/PPM store (n+1)/2\n"
            "(16-bit by default); EXR/TIFF/PFM store n itself, components in [-1,1]. --convention dx\n"
            "flips y (DirectX/Unreal); gl (default) is y up (OpenGL/Blender/Unity).",
            {{"out", true, "output image", "OUT", 'o'},
             {"convention", true, "gl (y up, default) or dx (y down)", "gl|dx"},
             {"depth", true, "PNG/PPM bits per sample: 8 or 16 (default 16)", "BITS"}},
            runNormals};
}

}  // namespace

PTMKIT_COMMAND(makeNormalsCommand)

}  // namespace ptmkit
