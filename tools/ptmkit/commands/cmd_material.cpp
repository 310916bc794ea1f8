// SPDX-License-Identifier: Apache-2.0
// ptmkit material FILE -o OUT.gltf|OUT.glb|FOLDER [--tile] [--convention gl|dx] [--mask M]:
// the PTM as a PBR material (ptm/material.hpp), written as glTF 2.0 or loose maps.
#include <cstdio>

#include "cli.hpp"
#include "file_plan.hpp"
#include "inputs.hpp"
#include "material_files.hpp"
#include "ptm/material.hpp"
#include "ptm/relight.hpp"

namespace ptmkit {
namespace {

int runMaterial(const Args& args) {
    args.expectPositionals(1, "one FILE");
    const std::string in = args.positionals()[0], out = args.require("out");
    const std::string convention = args.get("convention", "gl");
    if (convention != "gl" && convention != "dx")
        throw UsageError("--convention: 'gl' or 'dx', not '" + convention + "'");
    const MaterialLayout layout = materialLayoutFor(out);
    if (convention == "dx" && layout != MaterialLayout::Folder)
        throw UsageError("--convention dx: glTF normal textures are +y up (gl); dx applies to a folder of maps");
    if (inputTypeFor(in) == InputType::Rti)
        throw UsageError("material: FILE must be a PTM (.ptm or coefficient image)");
    FilePlan files;
    files.input(in, "FILE");
    if (const auto mask = args.get("mask")) files.input(*mask, "--mask");
    if (layout != MaterialLayout::Folder)
        files.output(out, "-o", kMaterialOutput);
    else
        checkOutputFolder(out.back() == '/' ? out.substr(0, out.size() - 1) : out);  // its parent must exist
    files.check();

    const ptm::Ptm p = loadPtm(in, args);
    materialToFiles(in, p, out, args);
    return 0;
}

Command makeMaterialCommand() {
    return {"material",
            "PBR material of a PTM: glTF 2.0 (.gltf + PNGs, or .glb) or a folder of loose maps",
            "ptmkit material FILE -o OUT.gltf|OUT.glb|FOLDER/ [--tile] [--convention gl|dx] [--mask M]\n\n"
            "Base colour (the shading divided out), tangent-space normals, roughness (from the sharpness of\n"
            "each pixel's reflectance lobe), occlusion (from the relief) and height (ptmkit height). OUT.gltf\n"
            "writes OUT_basecolor.png, OUT_normal.png, OUT_orm.png (occlusion, roughness, metallic) and\n"
            "OUT_height.png beside it; OUT.glb holds the three textures and writes OUT_height.png beside it;\n"
            "a folder gets basecolor.png, normal.png, roughness.png, ao.png, height.png (a folder holding\n"
            "other files is refused). --tile: the texture tiles (periodic height and occlusion; the glTF plane\n"
            "shows 2x2 repeats). --convention dx flips y in a folder's normal.png (glTF is always gl).",
            {{"out", true, "output .gltf, .glb or folder", "OUT", 'o'},
             {"tile", false, "the texture tiles"},
             {"convention", true, "loose normal map: gl (y up, default) or dx (y down)", "gl|dx"},
             {"mask", true, "mask image: nonzero pixels are used for the height", "M"}},
            runMaterial};
}

}  // namespace

PTMKIT_COMMAND(makeMaterialCommand)

}  // namespace ptmkit
