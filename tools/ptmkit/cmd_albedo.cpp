// SPDX-License-Identifier: Apache-2.0
// ptmkit albedo FILE -o a.png: a light-independent colour map (the "base colour" of engines).
#include <algorithm>

#include "cli.hpp"
#include "file_plan.hpp"
#include "image_save.hpp"
#include "inputs.hpp"
#include "ptm/relight.hpp"

namespace ptmkit {
namespace {

// Albedo of pixel i from its polynomials evaluated at (u, v) (peak) or averaged over the disk.
void albedoOf(const ptm::Ptm& p, std::size_t i, bool peak, float u, float v, float* rgb) {
    // Mean of a0·u² + a1·v² + a2·uv + a3·u + a4·v + a5 over the unit disk: a0/4 + a1/4 + a5.
    auto value = [&](int base) {
        return peak ? polynomialAt(p, base, i, u, v)
                    : 0.25f * (p.plane(base)[i] + p.plane(base + 1)[i]) + p.plane(base + 5)[i];
    };
    if (p.kind() == ptm::PtmFormat::Lrgb) {
        const float lum = value(0);
        for (int c = 0; c < 3; ++c) rgb[c] = p.plane(ptm::lrgbColourPlane(c))[i] * lum;
    } else {
        for (int c = 0; c < 3; ++c) rgb[c] = value(ptm::rgbCoeffPlane(c, 0));
    }
    for (int c = 0; c < 3; ++c) rgb[c] = std::clamp(rgb[c], 0.0f, 1.0f);
}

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
    FloatImage img{p.width(), p.height(), 3, {}, {"R", "G", "B"}, {{"ptm:albedo", method}}};
    if (method == "front") {
        img.pixels = ptm::relightFloat(p, {0, 0, 1}, {}, exec);
    } else {
        img.pixels.resize(p.pixelCount() * 3);
        // peak: the maximum of the luminance polynomial, where polynomialNormal puts it (the
        // surface normal, lambertianNormal, lies beyond it on tilted facets).
        for (std::size_t i = 0; i < p.pixelCount(); ++i) {
            float u = 0, v = 0;
            if (method == "peak") {
                float a[6];  // the luminance polynomial (RGB: 0.299 R + 0.587 G + 0.114 B, as the core's)
                for (int k = 0; k < 6; ++k)
                    a[k] = p.kind() == ptm::PtmFormat::Lrgb ? p.plane(k)[i]
                                                            : 0.299f * p.plane(ptm::rgbCoeffPlane(0, k))[i] +
                                                                  0.587f * p.plane(ptm::rgbCoeffPlane(1, k))[i] +
                                                                  0.114f * p.plane(ptm::rgbCoeffPlane(2, k))[i];
                const ptm::Vec3 n = ptm::polynomialNormal(a);
                u = n.x, v = n.y;
            }
            albedoOf(p, i, method == "peak", u, v, &img.pixels[3 * i]);
        }
    }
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
