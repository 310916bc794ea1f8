// SPDX-License-Identifier: Apache-2.0
#pragma once
// Relightable inputs of the tool: a PTM (.ptm or coefficient image) or an HSH .rti, as the core's
// ptm::Reflectance. Commands that only render (relight, info, convert's fitting) go through this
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

/// Least-squares PTM of `kind` reproducing `source` over `lightCount` directions spread evenly
/// over the unit disk of (lu, lv) (so the fit weighs the whole hemisphere of lights alike).
/// Exact when `source` is a PTM polynomial of that kind.
ptm::Ptm fitPtmTo(const ptm::Reflectance& source, ptm::PtmFormat kind, int lightCount, const Args& args);

/// RMS difference (in 0..255 levels) between the unclamped functions of `source` and `fit`
/// under the same light directions as the fits: what a least-squares refit loses.
double refitRmsError(const ptm::Reflectance& source, const ptm::Reflectance& fit, int lightCount);

/// HSH of `order` (2 or 3) fitted to `source` over the same light directions (ptm::HshFitter:
/// ridge and byte ranges chosen by the error of the file as written): the .rti file's bytes.
std::vector<std::uint8_t> fitHshTo(const ptm::Reflectance& source, int order, int lightCount, const Args& args);

}  // namespace ptmkit
