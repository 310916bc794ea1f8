// SPDX-License-Identifier: Apache-2.0
#pragma once
// Loading the reflectance inputs the commands accept, and the coefficient-image layout used for
// EXR/TIFF (shared by `convert` in both directions).
//
// Coefficient images use the core's layout (ptm/coeff_image.hpp: float units, channels
// a0..a5 R G B or R.a0..B.a5) plus the attribute "ptm:kind" = "LRGB" | "RGB" and the PTM's
// own "ptm:*" attributes.

#include <string>

#include "cli.hpp"
#include "image_save.hpp"
#include "ptm/format.hpp"
#include "ptm/model.hpp"
#include "ptm/relight.hpp"
#include "ptm/rti.hpp"

namespace ptmkit {

/// What an input path is: a web RTI folder (the folder or its info.json), else by extension:
/// .ptm, .rti (HSH), .exr/.tif/.tiff (coefficients).
enum class InputType { Ptm, Rti, Coefficients, Web };
/// UsageError naming the path for any other extension.
InputType inputTypeFor(const std::string& path);

/// A PTM as a coefficient image.
FloatImage toCoefficientImage(const ptm::Ptm& ptm);
/// A coefficient image as a PTM, channels found as ptm::findCoeffChannels does. ptm::Error naming
/// `path` for another channel count or non-finite values.
ptm::Ptm fromCoefficientImage(const FloatImage& image, const std::string& path);

/// Reads a .ptm, a coefficient image or a web RTI that stores a PTM (type ptm, rgb/lrgb) as a PTM
/// (HSH .rti files are not PTMs: callers that accept them handle them first). ptm::Error naming
/// the file when it is unreadable or invalid.
ptm::Ptm loadPtm(const std::string& path, const Args& args);

/// True for an HSH input: an .rti file, or a web RTI that stores one (type hsh, rgb).
bool isHshInput(const std::string& path);
/// Reads an HSH input (isHshInput) as an Rti.
ptm::Rti loadRti(const std::string& path, const Args& args);

/// Writes a PTM by the output's extension: .ptm (with `options`), else a coefficient image
/// (.exr/.tif; FilePlan has checked the extension).
void savePtm(const std::string& path, const ptm::Ptm& ptm, const ptm::WriteOptions& options = {});

/// Throws ptm::Error naming `path` when its folder does not exist (checked before long work,
/// so a typo in -o does not cost the whole computation).
void checkOutputFolder(const std::string& path);

}  // namespace ptmkit
