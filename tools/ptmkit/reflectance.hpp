// SPDX-License-Identifier: Apache-2.0
#pragma once
// Relightable inputs of the tool: a PTM (.ptm or coefficient image) or an HSH .rti, as the core's
// ptm::Reflectance. Commands that only render (relight, info, convert's refits) go through this
// so .rti works wherever it can; commands that need PTM coefficients (normals, albedo) use loadPtm().

#include <cstdint>
#include <string>
#include <vector>

#include "cli.hpp"
#include "report.hpp"
#include "ptm/model.hpp"
#include "ptm/reflectance.hpp"
#include "ptm/rti.hpp"

namespace ptmkit {

/// Reads FILE (.ptm, .rti, coefficient .exr/.tif) as the core's ptm::Reflectance (a PTM or an
/// HSH RTI). ptm::Error naming it when invalid.
ptm::Reflectance loadReflectance(const std::string& path, const Args& args);

/// `ptmkit info` of an HSH .rti file.
ReportValue describeRtiFile(const std::string& path, bool headerOnly);
/// `ptmkit info` of a web RTI folder (its info.json and layout; the planes unless headerOnly).
ReportValue describeWebRti(const std::string& path, bool headerOnly, const Args& args);

}  // namespace ptmkit
