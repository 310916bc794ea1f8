// SPDX-License-Identifier: Apache-2.0
// ptmkit relight FILE --light x,y[,z] -o OUT, or a sweep of lights around the hemisphere.
#include <cmath>
#include <cstdio>
#include <cstring>

#include "cli.hpp"
#include "file_plan.hpp"
#include "image_save.hpp"
#include "inputs.hpp"
#include "reflectance.hpp"
#include "ptm/error.hpp"

namespace ptmkit {
namespace {

ptm::RelightParams parseParams(const Args& args) {
    ptm::RelightParams p;
    const std::string mode = args.get("mode", "default");
    if (mode == "default")
        p.mode = ptm::RelightMode::Default;
    else if (mode == "diffuse-gain")
        p.mode = ptm::RelightMode::DiffuseGain;
    else if (mode == "specular")
        p.mode = ptm::RelightMode::Specular;
    else if (mode == "normals")
        p.mode = ptm::RelightMode::Normals;
    else
        throw UsageError("--mode: '" + mode + "' is not one of default, diffuse-gain, specular, normals");
    p.gain = float(args.getDouble("gain", p.gain));
    p.kd = float(args.getDouble("kd", p.kd));
    p.ks = float(args.getDouble("ks", p.ks));
    p.exponent = float(args.getDouble("exponent", p.exponent));
    if (p.exponent < 0) throw UsageError("--exponent must be >= 0");
    if ((args.has("gain") && p.mode != ptm::RelightMode::DiffuseGain) ||
        ((args.has("kd") || args.has("ks") || args.has("exponent")) && p.mode != ptm::RelightMode::Specular))
        throw UsageError("--gain applies to --mode diffuse-gain, --kd/--ks/--exponent to --mode specular");
    return p;
}

// "out.png" -> "out_007.png".
std::string framePath(const std::string& out, int index, int count) {
    const auto slash = out.find_last_of('/');
    auto dot = out.find_last_of('.');
    if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) dot = out.size();
    // At least 3 digits, more when count needs them, so the names sort in order.
    std::string num = std::to_string(index);
    const std::size_t digits = std::max<std::size_t>(3, std::to_string(count - 1).size());
    if (num.size() < digits) num.insert(0, digits - num.size(), '0');
    return out.substr(0, dot) + "_" + num + out.substr(dot);
}

// A frame, 8-bit or float depending on the output type.
struct Frame {
    std::vector<std::uint8_t> bytes;
    std::vector<float> floats;
};

Frame render(const ptm::Reflectance& r, ptm::Vec3 light, const ptm::RelightParams& p, bool asFloat,
             const ptm::Exec& exec) {
    Frame f;
    if (asFloat)
        f.floats = r.relightFloat(light, p, exec);
    else
        f.bytes = r.relight8(light, p, exec).pixels;
    return f;
}

void save(const std::string& path, int w, int h, const Frame& f) {
    if (!f.floats.empty())
        writeImage(path, FloatImage{w, h, 3, f.floats, {"R", "G", "B"}, {}});
    else
        writeImage8(path, w, h, 3, f.bytes.data());
}

// Copies frame `index` of `count` into a strip w*count wide.
template <class T>
void blit(const std::vector<T>& frame, std::vector<T>& strip, int w, int h, int index, int count) {
    const std::size_t row = std::size_t(w) * 3;
    if (strip.empty()) strip.resize(row * count * h);
    for (int y = 0; y < h; ++y)
        std::memcpy(strip.data() + (std::size_t(y) * count + index) * row, frame.data() + y * row, row * sizeof(T));
}

int runRelight(const Args& args) {
    args.expectPositionals(1, "one FILE");
    const std::string in = args.positionals()[0], out = args.require("out");
    FilePlan files;
    files.input(in, "FILE");
    files.output(out, "-o", kImageOutput);
    const ptm::RelightParams params = parseParams(args);
    const bool sweep = args.has("sweep");
    if (sweep == args.has("light")) throw UsageError("give either --light x,y[,z] or --sweep N");
    if (!sweep && (args.has("strip") || args.has("elevation")))
        throw UsageError("--strip and --elevation apply to --sweep");
    const int count = args.getInt("sweep", 1);
    if (count < 1 || count > 3600) throw UsageError("--sweep: N must be in 1..3600");
    const double elevation = args.getDouble("elevation", 45.0);
    // Above the surface (z > 0), the rule --light and .lp files follow too.
    if (!(elevation > 0.0 && elevation <= 90.0)) throw UsageError("--elevation: degrees above 0, at most 90");
    if (sweep && !args.has("strip"))
        for (int k = 0; k < count; ++k)
            files.output(framePath(out, k, count), "-o (frame " + std::to_string(k) + ")", kImageOutput);
    files.check();
    const bool asFloat = isFloatType(imageTypeFor(out));

    const ptm::Reflectance source = loadReflectance(in, args);
    const int w = source.width(), h = source.height();
    if (sweep && args.has("strip") && std::size_t(w) * count > std::size_t(1) << 20)
        throw UsageError("--strip: " + std::to_string(count) + " frames of width " + std::to_string(w) +
                         " make a strip wider than 1048576 pixels");
    if (!sweep) {
        save(out, w, h, render(source, *args.getLight("light"), params, asFloat, makeExec(args)));
        return 0;
    }
    // Lights on a cone of the given elevation, starting at the image's right, counter-clockwise.
    Progress progress("relighting " + std::to_string(count) + " lights", args.quiet());
    const ptm::Exec exec = makeExec(args);
    Frame strip;
    const double el = elevation * M_PI / 180.0;
    for (int k = 0; k < count; ++k) {
        const double az = 2.0 * M_PI * k / count;
        const ptm::Vec3 light{float(std::cos(el) * std::cos(az)), float(std::cos(el) * std::sin(az)),
                              float(std::sin(el))};
        Frame f = render(source, light, params, asFloat, exec);
        if (args.has("strip")) {
            if (asFloat)
                blit(f.floats, strip.floats, w, h, k, count);
            else
                blit(f.bytes, strip.bytes, w, h, k, count);
        } else {
            save(framePath(out, k, count), w, h, f);
        }
        progress.update(double(k + 1) / count);
    }
    if (args.has("strip")) save(out, w * count, h, strip);
    return 0;
}

Command makeRelightCommand() {
    return {"relight",
            "render a PTM (or HSH .rti) under a light, or a sweep of lights",
            "ptmkit relight FILE --light x,y[,z] -o OUT.png|.exr|.tif|.pfm|.ppm [--mode MODE ...]\n"
            "       ptmkit relight FILE --sweep N [--elevation DEG] [--strip] -o OUT.png\n\n"
            "Lights: x to the right, y up, z toward the viewer; normalised (x,y alone: z = sqrt(1-x²-y²)).\n"
            "PNG/PPM are 8-bit; EXR/TIFF/PFM keep floats in [0,1]. --sweep writes OUT_000.png,\n"
            "OUT_001.png, ... for N lights around the hemisphere (or one strip image with --strip).",
            {{"light", true, "light direction x,y or x,y,z (normalised)", "x,y[,z]"},
             {"out", true, "output image", "OUT", 'o'},
             {"mode", true, "default | diffuse-gain | specular | normals", "MODE"},
             {"gain", true, "diffuse-gain: gain (default 2)", "G"},
             {"kd", true, "specular: diffuse weight (default 0.4)", "KD"},
             {"ks", true, "specular: specular weight (default 0.7)", "KS"},
             {"exponent", true, "specular: Blinn-Phong exponent (default 75)", "E"},
             {"sweep", true, "render N lights around the hemisphere", "N"},
             {"elevation", true, "sweep: light elevation above the surface in degrees (default 45)", "DEG"},
             {"strip", false, "sweep: write one image with all frames side by side"}},
            runRelight};
}

}  // namespace

PTMKIT_COMMAND(makeRelightCommand)

}  // namespace ptmkit
