// SPDX-License-Identifier: Apache-2.0
// ptmkit convert IN OUT: between PTM variants, from HSH .rti, and to/from coefficient EXR/TIFF.
#include <cstdio>

#include "cli.hpp"
#include "file_plan.hpp"
#include "image_save.hpp"
#include "inputs.hpp"
#include "reflectance.hpp"
#include "ptm/error.hpp"
#include "ptm/file_io.hpp"
#include "ptm/format.hpp"
#include "ptm/web_rti.hpp"

namespace ptmkit {
namespace {

struct Target {
    bool ptmFile = false;
    ptm::PtmFormat kind = ptm::PtmFormat::Lrgb;
    ptm::WriteParams write;
};

// Decides the output variant from the options and what the input was.
Target decideTarget(const Args& args, const std::string& out, const ptm::FileInfo* inputFile, ptm::PtmFormat inputKind,
                    bool inputIsHsh) {
    Target t;
    t.ptmFile = fileExtension(out) == "ptm";  // else a coefficient .exr/.tif (FilePlan checked)
    const auto format = args.get("format");
    ptm::FileFormat f = ptm::FileFormat::Unknown;
    if (format) {
        if (*format == "lrgb")
            f = ptm::FileFormat::Lrgb;
        else if (*format == "rgb")
            f = ptm::FileFormat::Rgb;
        else if (*format == "jpeg-lrgb")
            f = ptm::FileFormat::JpegLrgb;
        else
            throw UsageError("--format: lrgb, rgb or jpeg-lrgb, not '" + *format + "'");
    } else if (args.has("jpeg")) {
        f = ptm::FileFormat::JpegLrgb;
    } else if (inputFile && t.ptmFile) {  // keep the input's variant where it is writable
        f = inputFile->format == ptm::FileFormat::JpegRgb ? ptm::FileFormat::Rgb : inputFile->format;
        if (f != ptm::FileFormat::Rgb && f != ptm::FileFormat::Lrgb && f != ptm::FileFormat::JpegLrgb)
            f = ptm::FileFormat::Unknown;
    }
    if (args.has("jpeg") && f != ptm::FileFormat::JpegLrgb) throw UsageError("--jpeg needs --format jpeg-lrgb");
    if (!t.ptmFile && (f == ptm::FileFormat::JpegLrgb || args.has("version")))
        throw UsageError("--jpeg, --format jpeg-lrgb and --version apply to .ptm outputs");
    // An HSH file has three independent colour functions: RGB keeps them unless asked otherwise.
    t.kind = f == ptm::FileFormat::Unknown ? (inputIsHsh ? ptm::PtmFormat::Rgb : inputKind)
             : f == ptm::FileFormat::Rgb   ? ptm::PtmFormat::Rgb
                                           : ptm::PtmFormat::Lrgb;
    t.write.format = f;
    t.write.jpegQuality = args.getInt("jpeg", inputFile && inputFile->jpegQuality > 0 ? inputFile->jpegQuality : 95);
    if (t.write.jpegQuality < 1 || t.write.jpegQuality > 100) throw UsageError("--jpeg: quality in 1..100");
    const std::string version =
        args.get("version", inputFile && inputFile->version == "PTM_1.1" ? "PTM_1.1" : "PTM_1.2");
    if (version != "PTM_1.1" && version != "PTM_1.2") throw UsageError("--version: PTM_1.1 or PTM_1.2");
    t.write.version = version;
    return t;
}

// The core's refits, with a progress bar.
ptm::Ptm fitPtmWithProgress(const ptm::Reflectance& source, ptm::PtmFormat kind, int lights, const Args& args) {
    Progress progress("fitting PTM", args.quiet());
    return ptm::fitPtmTo(source, kind, lights, makeExec(args, &progress));
}

std::vector<std::uint8_t> fitHshWithProgress(const ptm::Reflectance& source, int order, int lights, const Args& args) {
    Progress progress("fitting HSH", args.quiet());
    return ptm::fitHshTo(source, order, lights, makeExec(args, &progress));
}

// A web RTI in a basis of its own reaches .ptm/.rti only by a refit: say what it loses.
void reportRefit(const Args& args, const ptm::Reflectance& source, const ptm::Reflectance& fit, int lights) {
    if (!args.quiet())
        std::fprintf(stderr, "least-squares refit: RMS error %.3f (of 255) over %d lights\n",
                     ptm::refitRmsError(source, fit, lights, makeExec(args)), lights);
}

// Any input -> HSH .rti: a fit to the input's function sampled under `lights` directions.
int convertToHsh(const Args& args, const std::string& in, const std::string& out, int lights) {
    if (args.has("format") || args.has("jpeg") || args.has("version"))
        throw UsageError("--format, --jpeg and --version apply to .ptm outputs, not .rti");
    const int order = args.getInt("order", 3);
    if (order != 2 && order != 3) throw UsageError("--order: 2 or 3");
    const ptm::Reflectance source = loadReflectance(in, args);
    const std::vector<std::uint8_t> bytes = fitHshWithProgress(source, order, lights, args);
    if (source.isWeb()) reportRefit(args, source, ptm::Reflectance::decode(bytes, out), lights);
    ptm::writeFileAtomically(out, bytes);
    return 0;
}

int runConvert(const Args& args) {
    args.expectPositionals(2, "IN and OUT");
    const std::string in = args.positionals()[0], out = args.positionals()[1];
    const int lights = args.getInt("lights", 100);
    if (lights < 16 || lights > 10000) throw UsageError("--lights: 16..10000");
    // HSH inputs, and web RTIs that are no PTM, reach a .ptm by a least-squares fit.
    const bool hsh = isHshInput(in) || (inputTypeFor(in) == InputType::Web && !ptm::webIsPtm(ptm::readWebRtiInfo(in)));
    FilePlan files;
    files.input(in, "IN");
    files.output(out, "OUT", kReflectanceOutput);
    files.check();
    if (fileExtension(out) == "rti") return convertToHsh(args, in, out, lights);
    if (args.has("order")) throw UsageError("--order applies to .rti outputs");

    ptm::Ptm result;
    if (hsh) {
        const Target t = decideTarget(args, out, nullptr, ptm::PtmFormat::Rgb, true);
        const ptm::Reflectance source = loadReflectance(in, args);
        result = fitPtmWithProgress(source, t.kind, lights, args);
        if (source.isWeb()) reportRefit(args, source, ptm::Reflectance(result), lights);
        savePtm(out, result, t.write);
        return 0;
    }
    ptm::Ptm source = loadPtm(in, args);
    const bool fromPtmFile = inputTypeFor(in) == InputType::Ptm;
    const Target t = decideTarget(args, out, fromPtmFile ? &source.file : nullptr, source.kind(), false);
    if (t.kind == source.kind()) {
        result = std::move(source);
    } else if (t.kind == ptm::PtmFormat::Rgb) {
        result = ptm::lrgbToRgb(source);
    } else {
        // RGB -> LRGB has no exact answer: fit colour x luminance to the three polynomials.
        auto attributes = source.attributes;
        result = fitPtmWithProgress(ptm::Reflectance(std::move(source)), ptm::PtmFormat::Lrgb, lights, args);
        result.attributes = attributes;
    }
    savePtm(out, result, t.write);
    return 0;
}

Command makeConvertCommand() {
    return {"convert",
            "convert between PTM variants, HSH .rti and coefficient EXR/TIFF",
            "ptmkit convert IN OUT [--format lrgb|rgb|jpeg-lrgb] [--jpeg Q] [--version PTM_1.1|PTM_1.2]\n"
            "       ptmkit convert IN OUT.rti [--order 2|3]\n\n"
            "IN: .ptm (any readable variant), .rti (HSH), a coefficient .exr/.tif (9 or 18 channels), or a\n"
            "web RTI folder (a ptm type converts exactly; other types by the fit below, its error reported).\n"
            "OUT: .ptm, an HSH .rti (order 3 by default), or a coefficient .exr/.tif (float units: file value / 255).\n"
            "A .ptm output keeps the input's variant, version and JPEG quality unless told otherwise.\n"
            "LRGB -> RGB is exact. RGB -> LRGB and HSH -> PTM fit a PTM by least squares to the input's\n"
            "function sampled under --lights directions spread over the hemisphere (HSH -> RGB by default);\n"
            "PTM -> HSH fits hemispherical harmonics to it the same way.",
            {{"format", true, "output variant: lrgb, rgb or jpeg-lrgb", "FMT"},
             {"jpeg", true, "JPEG quality 1..100 (implies --format jpeg-lrgb)", "Q"},
             {"version", true, "PTM_1.1 or PTM_1.2 (.ptm outputs)", "V"},
             {"lights", true, "light directions of a least-squares fit (default 100)", "N"},
             {"order", true, "HSH order of an .rti output: 2 or 3 (default)", "N"}},
            runConvert};
}

}  // namespace

PTMKIT_COMMAND(makeConvertCommand)

}  // namespace ptmkit
