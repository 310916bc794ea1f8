#pragma once
// A relightable input of the tool: a PTM (.ptm or coefficient image) or an HSH .rti. Commands
// that only render (relight, info, convert's fitting) go through this so .rti works wherever
// it can; commands that need PTM coefficients (normals, albedo) use loadPtm().

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "cli.hpp"
#include "report.hpp"
#include "ptm/model.hpp"
#include "ptm/relight.hpp"
#include "ptm/rti.hpp"

namespace ptmkit {

class Reflectance {
public:
    virtual ~Reflectance() = default;
    virtual int width() const = 0;
    virtual int height() const = 0;
    /// w*h*3 RGB, top row first, clamped to [0,1] / rounded to bytes as the core does.
    virtual std::vector<std::uint8_t> relight8(ptm::Vec3 light, const ptm::RelightParams& params,
                                               const ptm::Exec& exec) const = 0;
    virtual std::vector<float> relightFloat(ptm::Vec3 light, const ptm::RelightParams& params,
                                            const ptm::Exec& exec) const = 0;
    /// Unclamped RGB of rows [y0, y1) under `light` into out[(y1-y0)*w*3] (to fit a PTM to the
    /// function). Thread-safe: fitPtmTo calls it for several lights at once.
    virtual void sample(ptm::Vec3 light, int y0, int y1, float* out) const = 0;
};

/// Reads FILE (.ptm, .rti, coefficient .exr/.tif). ptm::Error naming it when invalid.
std::unique_ptr<Reflectance> loadReflectance(const std::string& path, const Args& args);

/// An HSH .rti file as a Reflectance (hsh.cpp).
std::unique_ptr<Reflectance> loadHshReflectance(const std::string& path, const Args& args);

/// A PTM as a Reflectance.
std::unique_ptr<Reflectance> reflectanceOf(ptm::Ptm ptm);

/// `ptmkit info` of an HSH .rti file.
ReportValue describeRtiFile(const std::string& path, bool headerOnly);

/// Least-squares PTM of `kind` reproducing `source` over `lightCount` directions spread evenly
/// over the unit disk of (lu, lv) (so the fit weighs the whole hemisphere of lights alike).
/// Exact when `source` is a PTM polynomial of that kind.
ptm::Ptm fitPtmTo(const Reflectance& source, ptm::Kind kind, int lightCount, const Args& args);

/// HSH of `order` (2 or 3) fitted to `source` over the same light directions (ptm::HshFitter:
/// ridge and byte ranges chosen by the error of the file as written).
ptm::Rti fitHshTo(const Reflectance& source, int order, int lightCount, const Args& args);

}  // namespace ptmkit
