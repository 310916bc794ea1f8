// SPDX-License-Identifier: Apache-2.0
#pragma once
/// @file web_rti.hpp
/// The web RTI format that relight (CNR-ISTI) writes and OpenLIME displays: a folder with
/// `info.json` and coefficient planes stored three to a JPEG, in an `image`, `deepzoom`,
/// `tarzoom` or `itarzoom` layout (docs/web.md). Read into dequantised float planes, relit with
/// OpenLIME's formulas, and published from any coefficient model.

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "ptm/exec.hpp"
#include "ptm/image.hpp"
#include "ptm/model.hpp"
#include "ptm/rti.hpp"

namespace ptm {

/// The light basis of a web RTI (info.json "type").
enum class WebType { Ptm, Hsh, Sh, Rbf, Bilinear };
/// How its planes make colour (info.json "colorspace").
enum class WebColourspace { Rgb, Lrgb, Mrgb, Mycc };
/// How its JPEGs are laid out in the folder.
enum class WebLayout { Image, DeepZoom, TarZoom, ITarZoom };

const char* webTypeName(WebType t);
const char* webColourspaceName(WebColourspace c);
const char* webLayoutName(WebLayout l);
/// The layout named `name` ("image", "deepzoom", "tarzoom", "itarzoom"); throws ptm::Error otherwise.
WebLayout webLayoutFromName(const std::string& name);

/// A web RTI in memory: the info.json facts and the planes at full resolution.
struct WebRti {
    int width = 0, height = 0;
    WebType type = WebType::Ptm;
    WebColourspace colourspace = WebColourspace::Rgb;
    WebLayout layout = WebLayout::Image;  ///< as read (publish chooses its own)
    int nplanes = 0;
    std::array<int, 3> yccPlanes{0, 0, 0};  ///< mycc only
    std::vector<float> lights;              ///< x, y, z per light (rbf interpolates between them)
    int resolution = 0;                     ///< bilinear: side of the light grid
    float sigma = 0;
    int quality = 0;  ///< JPEG quality when info.json names it (0: unknown)
    double pixelSizeInMM = 0;
    /// Per plane: stored value = (byte / 255 - bias) * scale; range: PCA basis quantisation.
    std::vector<float> scale, bias, range;
    /// mrgb/mycc: the PCA basis as OpenLIME dequantises it, ((nplanes + 1) * dimensions * 3)
    /// floats, entry (plane, dimension, channel) at ((plane * dimensions) + dimension) * 3 + channel;
    /// plane 0 is the mean.
    std::vector<float> basis;
    /// Plane p holds width*height dequantised values at planes[p * width * height], top row first.
    std::vector<float> planes;

    std::size_t pixelCount() const noexcept { return std::size_t(width) * std::size_t(height); }
    const float* plane(int p) const noexcept { return planes.data() + std::size_t(p) * pixelCount(); }
    float* plane(int p) noexcept { return planes.data() + std::size_t(p) * pixelCount(); }
    int jpegCount() const noexcept { return (nplanes + 2) / 3; }
    /// Light dimensions of the PCA basis: number of lights (rbf) or resolution² (bilinear).
    int dimensions() const noexcept;
};

/// True when `path` is a folder holding info.json, or a file named info.json.
bool isWebRtiPath(const std::string& path);
/// Reads a web RTI from its folder or its info.json, in whichever layout the folder holds
/// (image first, then itarzoom, tarzoom, deepzoom). Every size and offset is checked against
/// the files before allocating; throws ptm::Error naming the file and field.
WebRti readWebRti(const std::string& path, const Exec& exec = {});
/// What readWebRti checks and learns without decoding a plane: the info.json facts and the
/// layout (planes left empty).
WebRti readWebRtiInfo(const std::string& path);

/// OpenLIME's light weights for `light` (its x, y; z follows from them, the disc is clamped):
/// (nplanes + 1) * 3 floats, entry 3 * i + channel, as its shader receives them.
std::vector<float> webLightWeights(const WebRti& web, Vec3 light);
/// Unclamped RGB of rows [y0, y1) under `light`, as OpenLIME's shader computes it:
/// out[((y - y0) * width + x) * 3 + c].
void relightWebRows(const WebRti& web, Vec3 light, int y0, int y1, float* out);
/// The relit image, clamp(v, 0, 1) * 255 rounded.
Image8 relightWeb8(const WebRti& web, Vec3 light, const Exec& exec = {});
/// Per-pixel unit normals (w*h*3) as OpenLIME estimates them: three fixed lights, mixed by its matrix.
std::vector<float> computeNormals(const WebRti& web, const Exec& exec = {});

/// The PTM a ptm-type web RTI in rgb/lrgb stores (same polynomial, our plane order), if any.
bool webIsPtm(const WebRti& web);
Ptm webToPtm(const WebRti& web);
/// The HSH RTI an hsh-type rgb web RTI of 1, 4 or 9 terms stores (same coefficients), if any.
bool webIsRti(const WebRti& web);
Rti webToRti(const WebRti& web);
/// A web RTI holding `ptm` (type ptm, colourspace lrgb or rgb) or `rti` (type hsh, rgb; 3 bands).
WebRti webFromPtm(const Ptm& ptm);
/// The plane of a Ptm of `kind` that web plane p of webFromPtm holds.
int webPlaneSource(PtmFormat kind, int p);
WebRti webFromRti(const Rti& rti);

/// What publishWebRti writes.
struct PublishParams {
    WebLayout layout = WebLayout::Image;
    int tileSize = 256;    ///< tiled layouts
    int quality = 95;      ///< JPEG quality 1..100
    bool normals = false;  ///< also write normals (computeNormals, as a plane_like image "normals")
    /// Called with the staging folder before it replaces the destination: what an application
    /// adds to the publication (the viewer's index.html). Names it writes must be listed in
    /// `extraNames` so a later publication may replace them.
    std::function<void(const std::string& stagingDir)> addFiles;
    std::vector<std::string> extraNames;
};

/// Writes `web` as a web RTI folder `dir` (info.json as relight writes it, planes three to a
/// JPEG, per-plane scale/bias covering each plane's values, tiled pyramids from the float planes).
/// The folder is built beside `dir` and renamed into place: never half written. Refuses (ptm::Error)
/// a `dir` holding anything but a previous publication (its own names).
void publishWebRti(const WebRti& web, const std::string& dir, const PublishParams& options = {}, const Exec& exec = {});
/// publishWebRti(webFromPtm(ptm), ...) without copying the PTM's planes.
void publishWebRti(const Ptm& ptm, const std::string& dir, const PublishParams& options = {}, const Exec& exec = {});

}  // namespace ptm
