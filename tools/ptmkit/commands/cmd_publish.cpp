// SPDX-License-Identifier: Apache-2.0
// ptmkit publish IN -o DIR: a web RTI folder (relight / OpenLIME) from a PTM, an HSH .rti or
// another web RTI folder. The core's publishWebRti does the work; this file translates.
#include <string>

#include "cli.hpp"
#include "inputs.hpp"
#include "reflectance.hpp"
#include "ptm/error.hpp"
#include "ptm/web_rti.hpp"

namespace ptmkit {

/// The files an application adds to a publication: the hook the viewer's index.html uses.
/// Empty by default; a build with the viewer fills it (see cmd_publish.cpp's run).
ptm::PublishOptions publicationExtras(const Args& args);

namespace {

void publish(const std::string& in, const std::string& out, const ptm::PublishOptions& o, const Args& args) {
    const ptm::Exec exec = makeExec(args);
    switch (inputTypeFor(in)) {
        case InputType::Web:
            return ptm::publishWebRti(ptm::readWebRti(in, exec), out, o, exec);
        case InputType::Rti:
            return ptm::publishWebRti(ptm::webFromRti(ptm::readRti(in)), out, o, exec);
        case InputType::Ptm:
        case InputType::Coefficients:
            break;
    }
    ptm::publishWebRti(loadPtm(in, args), out, o, exec);
}

int runPublish(const Args& args) {
    args.expectPositionals(1, "one input FILE");
    const std::string in = args.positionals()[0], out = args.require("out");
    ptm::PublishOptions o = publicationExtras(args);
    try {
        o.layout = ptm::webLayoutFromName(args.get("layout", "image"));
    } catch (const ptm::Error& e) {
        throw UsageError("--layout: " + e.reason());
    }
    o.tileSize = args.getInt("tile-size", o.tileSize);
    if (o.tileSize < 16 || o.tileSize > 8192) throw UsageError("--tile-size: 16..8192");
    if (args.has("tile-size") && o.layout == ptm::WebLayout::Image)
        throw UsageError("--tile-size applies to tiled layouts");
    o.quality = args.getInt("quality", o.quality);
    if (o.quality < 1 || o.quality > 100) throw UsageError("--quality: 1..100");
    o.normals = args.has("normals");
    checkOutputFolder(out);
    publish(in, out, o, args);
    return 0;
}

Command makePublishCommand() {
    return {"publish",
            "write a web RTI folder (relight's format, shown by OpenLIME) from a PTM, HSH .rti or web RTI",
            "ptmkit publish IN -o DIR [--layout image|deepzoom|tarzoom|itarzoom] [--tile-size 256] [--quality Q]\n"
            "                [--normals]\n\n"
            "IN: .ptm (any variant), a coefficient .exr/.tif, an HSH .rti, or a web RTI folder (re-laid out).\n"
            "DIR gets info.json and the coefficient planes three to a JPEG (plane_N.jpg; tiled layouts: the\n"
            "pyramids built from the coefficients). DIR must not exist, be empty, or hold a previous\n"
            "publication: anything else is refused. The folder is built beside DIR and renamed into place.",
            {{"out", true, "output folder", "DIR", 'o'},
             {"layout", true, "image (default), deepzoom, tarzoom or itarzoom", "L"},
             {"tile-size", true, "tile side of the tiled layouts (default 256)", "N"},
             {"quality", true, "JPEG quality 1..100 (default 95)", "Q"},
             {"normals", false, "also write the normals (normals.jpg, or tiled like the planes)"}},
            runPublish};
}

}  // namespace

PTMKIT_COMMAND(makePublishCommand)

}  // namespace ptmkit
