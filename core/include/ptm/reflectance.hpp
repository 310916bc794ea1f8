// SPDX-License-Identifier: Apache-2.0
#pragma once
/// @file reflectance.hpp
/// A reflectance texture that is a PTM, an HSH RTI or a web RTI folder (web_rti.hpp), behind one
/// interface: what a program that only relights, samples or passes coefficients on needs,
/// whatever the file. The OIIO plugin and the ptmkit tool open every `.ptm`/`.rti` through it.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "ptm/exec.hpp"
#include "ptm/image.hpp"
#include "ptm/model.hpp"
#include "ptm/relight.hpp"
#include "ptm/rti.hpp"
#include "ptm/web_rti.hpp"

namespace ptm {

/// Which reflectance file a buffer holds.
enum class ReflectanceFormat { Unknown, Ptm, Rti };

/// A cheap look at a file's first bytes (a few KB are enough): a PTM starts with its version
/// line "PTM_1.x", an HSH RTI with '#' comment lines and then the type line "3" (a UTF-8 BOM is
/// skipped). Unknown when neither; the readers then say what is wrong.
ReflectanceFormat sniffReflectance(std::string_view head);

/// A PTM, an HSH RTI or a web RTI. Immutable once made, so const members may be called from many
/// threads. A web RTI that stores a PTM or an HSH RTI exactly (webIsPtm, webIsRti) also holds that
/// Ptm or Rti, so code written for them works on it; its default relighting stays OpenLIME's.
class Reflectance {
public:
    /// Takes the PTM; throws ptm::Error (naming `name`, the file it came from) for an empty one.
    explicit Reflectance(Ptm ptm, const std::string& name = {});
    /// Takes the RTI; throws ptm::Error (naming `name`) unless it has 1 or 3 bands of 1, 4 or 9
    /// terms and its sizes agree.
    explicit Reflectance(Rti rti, const std::string& name = {});

    /// Takes the web RTI (and the Ptm or Rti it stores exactly, if any).
    explicit Reflectance(WebRti web, const std::string& name = {});

    /// Decodes a `.ptm` or `.rti` held in memory, sniffed from its first bytes (`name` ending in
    /// ".rti" decides when they say neither). Throws ptm::Error naming `name`.
    static Reflectance decode(std::span<const std::uint8_t> bytes, const std::string& name = "<memory>",
                              const Exec& exec = {});
    /// Reads a `.ptm` or `.rti` file, sniffed like decode(), or a web RTI folder (the folder or
    /// its info.json: isWebRtiPath).
    static Reflectance read(const std::string& path, const Exec& exec = {});

    bool isPtm() const noexcept { return ptm_ != nullptr; }
    bool isRti() const noexcept { return rti_ != nullptr; }
    /// The PTM or the RTI held (nullptr for the other kind).
    const Ptm* ptm() const noexcept { return ptm_.get(); }
    const Rti* rti() const noexcept { return rti_.get(); }
    bool isWeb() const noexcept { return web_ != nullptr; }
    /// The web RTI held, or nullptr.
    const WebRti* web() const noexcept { return web_.get(); }

    int width() const noexcept;
    int height() const noexcept;

    /// The relit image, as relight8 / relightRti8 give it; for a web RTI in the default mode,
    /// as OpenLIME shows it (relightWeb8). The enhancement modes need a PTM or an HSH RTI
    /// (a PCA web RTI has only the default mode and Normals); otherwise ptm::Error.
    Image8 relight8(Vec3 light, const RelightParams& params = {}, const Exec& exec = {}) const;
    /// The relit float RGB image, w*h*3 in [0, 1], as relightFloat / relightRtiFloat give it.
    std::vector<float> relightFloat(Vec3 light, const RelightParams& params = {}, const Exec& exec = {}) const;
    /// The unclamped RGB function of rows [y0, y1) under `light` into out[(y1 - y0) * width * 3]
    /// (what a fit to this texture must see, not its clipped rendering); a 1-band RTI repeats its
    /// band. Throws ptm::Error for rows outside 0..height.
    void sample(Vec3 light, int y0, int y1, float* out) const;
    /// Per-pixel unit normals, w*h*3 floats: computeNormals or rtiNormals.
    std::vector<float> normals(const Exec& exec = {}) const;

    /// The coefficient image (ptm/coeff_image.hpp): one float channel per plane, named
    /// coeffChannelNames(kind) for a PTM, rtiChannelNames(bands, terms) for a 3-band RTI.
    int coefficientChannels() const noexcept;
    std::vector<std::string> coefficientChannelNames() const;
    /// Rows [y0, y1) of the coefficient image, interleaved: out[r * rowStride + x * channels + c].
    void coefficientRows(int y0, int y1, float* out, std::ptrdiff_t rowStride) const;

private:
    // Shared, not copied: the texture never changes, so copies of a Reflectance may share it.
    std::shared_ptr<const Ptm> ptm_;
    std::shared_ptr<const Rti> rti_;
    std::shared_ptr<const WebRti> web_;
};

/// Refits: one reflectance as another kind, fitted by least squares to its unclamped function
/// (Reflectance::sample) under `lightCount` lights from refitLights. The fit streams the source
/// in bands of rows; the result does not depend on exec.threads; exec.progress sees the bands.

/// `count` directions spread evenly over the disk |(lu, lv)| ≤ 0.98 (a sunflower spiral; the rim
/// itself would be grazing light), so every region of the light hemisphere weighs the same.
std::vector<Vec3> refitLights(int count);

/// The PTM of `kind` closest to `source` under the refit lights. Exact when `source` is a PTM
/// polynomial of that kind. `source`'s attributes are not carried over.
Ptm fitPtmTo(const Reflectance& source, Kind kind, int lightCount, const Exec& exec = {});

/// The HSH of `order` (2 or 3) fitted to `source` under the refit lights (HshFitter: ridge and
/// byte ranges chosen by the error of the file as written): the .rti file's bytes.
std::vector<std::uint8_t> fitHshTo(const Reflectance& source, int order, int lightCount, const Exec& exec = {});

/// The RMS difference, in 0..255 levels, between the unclamped functions of `source` and `fit`
/// (of the same size) under the refit lights: what a refit loses.
double refitRmsError(const Reflectance& source, const Reflectance& fit, int lightCount, const Exec& exec = {});

}  // namespace ptm
