// SPDX-License-Identifier: Apache-2.0
#pragma once
/// @file lights.hpp
/// Light directions for fitting: `.lp` files, and estimation from a reflective (chrome) sphere
/// photographed under the same lights (see docs/fitting.md).

#include <array>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "ptm/fit.hpp"
#include "ptm/image.hpp"
#include "ptm/model.hpp"

namespace ptm {

// ---------------------------------------------------------------------------------------------
// .lp files: a count line N, then N lines `filename x y z`.

/// One light of a .lp file.
struct LightEntry {
    std::string name;  ///< the file name as written (may contain spaces, a Windows path)
    std::string path;  ///< resolved path of the photo (readLp), or empty
    Vec3 direction;    ///< normalised
};

/// Parses .lp text. Accepts: names with spaces (the last three tokens are the numbers), tabs,
/// CRLF, a UTF-8 BOM, blank lines, decimal commas ("0,5"). Throws ptm::Error naming `source`, the
/// line and the problem for a missing/bad count, a count that does not match the lines, a bad
/// or missing number, a zero vector.
std::vector<LightEntry> parseLp(std::string_view text, const std::string& source = "<memory>");

/// Reads a .lp file and resolves each name to a photo: relative names against the .lp file's
/// folder ('\' read as '/'), then — for Windows or foreign absolute paths such as
/// `C:\shoot\jpeg-exports\IMG_1.JPG` — the base name in that folder. With `requireFiles`, a
/// name that resolves to no existing file is an error naming it and the paths tried.
std::vector<LightEntry> readLp(const std::string& path, bool requireFiles = true);

/// `.lp` text: N, then `name x y z` lines (6 decimals, '.' decimal point, LF).
std::string formatLp(std::span<const LightEntry> entries);
/// Writes formatLp atomically. Names must not contain line breaks (ptm::Error).
void writeLp(const std::string& path, std::span<const LightEntry> entries);

// ---------------------------------------------------------------------------------------------
// relight's .dome files (JSON): the geometry of a light dome or a set of lamps. Lengths in mm;
// origin at the image centre on the object plane, x to the image's right, y to its top, z up
// (toward the camera). The lights are in the photos' order (the .lp's, which names them).

/// How a .dome gives its lights.
enum class DomeLights {
    Directional,  ///< `directions` only: lamps at infinity
    Spherical,    ///< lamps on the dome's sphere: `directions` · domeDiameter/2 + (0, 0, verticalOffset)
    Lights3d,     ///< `positions3d`
};

/// The fields of a .dome file that the fit uses (others are kept out; `label` and `notes` are text).
struct Dome {
    std::string label, notes;
    double imageWidth = 0;      ///< width of the photos on the object plane, mm
    double domeDiameter = 0;    ///< mm
    double verticalOffset = 0;  ///< height of the dome's centre above the object plane, mm
    DomeLights lightConfiguration = DomeLights::Directional;
    std::vector<Vec3> directions;                 ///< unit vectors (from the dome's centre for Spherical)
    std::vector<Vec3> positions3d;                ///< mm
    std::vector<std::array<float, 3>> ledAdjust;  ///< per-light RGB gains (empty = none)
};

/// Parses .dome JSON (strict JSON; unknown members are ignored, as relight writes more, e.g.
/// `positionsSphere`). Throws ptm::Error naming `source`, the member (`positions3d[4].z`) and
/// the problem: bad JSON, a wrong type, an unknown lightConfiguration, a non-finite or zero
/// direction, a non-positive gain, a negative or non-finite length.
Dome parseDome(std::string_view text, const std::string& source = "<memory>");
/// Reads a .dome file. Texts above 1 MB are refused (thousands of lights take a few hundred kB).
Dome readDome(const std::string& path);
/// .dome JSON as relight writes it (every field; `positionsSphere` too when it can be computed).
std::string formatDome(const Dome& dome);
/// Writes formatDome atomically.
void writeDome(const std::string& path, const Dome& dome);

/// The lamps of a dome for the fit (FitParams::nearLights), or nullopt for a directional dome.
/// `count` is the number of photos (the .lp's lights): a dome with another count, a missing or
/// zero imageWidth or domeDiameter where they are needed, or a lamp at or below the object plane
/// is a ptm::Error naming `source` and the light.
std::optional<NearLights> domeNearLights(const Dome& dome, std::size_t count, const std::string& source = "<memory>");
/// A dome of lamps on a sphere of `radius` image widths around the image centre (relight-cli's
/// `-3 radius[:offset]`): Spherical, imageWidth 1, the given directions and vertical offset.
Dome sphericalDome(std::span<const Vec3> directions, double radius, double verticalOffset = 0);

// ---------------------------------------------------------------------------------------------
// Chrome sphere. Image coordinates: x right, y down, pixel centres at integer + 0.5.

/// The sphere's outline in the photos, in pixels.
struct Circle {
    double x = 0, y = 0, r = 0;
};

/// The circle of a mask image (sphere pixels bright, others dark; threshold: half the maximum):
/// centre = centroid, radius = sqrt(area/π). Throws when the mask is empty or is not round
/// (fewer than 90% of the circle's pixels inside the mask).
Circle circleFromMask(const ImageView& mask);

/// Where and how big the sphere may be when it is searched for (findSphere).
struct SphereSearch {
    Rect region;           ///< search region in pixels; empty (0x0) = the whole photo
    double minRadius = 0;  ///< 0 = max(8, region's smaller side / 12)
    double maxRadius = 0;  ///< 0 = half the region's smaller side
    /// Smallest fraction of the outline (5° sectors holding a radial edge) to accept a circle.
    double minCoverage = 0.3;
};

/// Finds the chrome sphere's circle in its photos without a mask: a gradient-directed circular
/// Hough transform on the per-pixel 3rd-brightest value over the photos (the rim stays, each
/// moving highlight drops out), on a log scale; the candidate whose outline shows in the most 5°
/// sectors wins, refined by a least-squares circle through its rim's edges.
/// Throws ptm::Error when no outline is supported well enough.
Circle findSphere(std::span<const ImageView> photos, const SphereSearch& options = {});

/// How highlights are found and turned into directions.
struct SphereParams {
    /// Focal length in pixels for the perspective model (principal point at the image centre);
    /// 0 = orthographic (viewer along +z everywhere).
    double focalLength = 0;
    /// Smallest (peak − median) inside the sphere, in [0,1] sample units, for a highlight to count.
    double minContrast = 0.2;
    /// A highlight blob larger than this fraction of the sphere's area is rejected (not a point light).
    double maxBlobFraction = 0.05;
};

/// What was found in one photo.
struct Highlight {
    bool found = false;
    double x = 0, y = 0;   ///< centroid, pixels
    double peak = 0;       ///< brightest sample in the sphere, [0,1]
    double threshold = 0;  ///< adaptive threshold used
    int area = 0;          ///< pixels of the chosen blob
    Vec3 light;            ///< the light direction (when found)
    std::string reason;    ///< why it was rejected (when not found)
};

/// Finds the specular highlight of a light in a photo of the sphere: luminance inside the circle
/// (its outer 3% excluded), threshold = median + 0.75·(peak − median), 4-connected blobs above
/// it, the blob with the largest summed excess wins, centroid weighted by the excess. Rejects
/// (found = false, reason set) low-contrast photos, oversized blobs and directions below the
/// horizon.
Highlight findHighlight(const ImageView& photo, const Circle& sphere, const SphereParams& options = {});

/// Mirror reflection: the light direction whose highlight appears at pixel (hx, hy) of the
/// sphere; `imageWidth/Height` locate the principal point for the perspective model.
Vec3 reflectedLight(const Circle& sphere, double hx, double hy, const SphereParams& options = {}, int imageWidth = 0,
                    int imageHeight = 0);

/// An 8-bit RGB picture for checking: the per-pixel maximum of the photos (dimmed), the circle
/// in green, each found highlight as a red cross labelled with its image index (yellow digits),
/// rejected images listed nowhere (their indices are reported separately).
Image8 sphereDiagnostic(std::span<const ImageView> photos, const Circle& sphere, std::span<const Highlight> highlights);

// ---------------------------------------------------------------------------------------------
// Lamp positions from two or more chrome spheres: each sphere reflects each lamp from another
// point, so the reflected rays meet at the lamp (orthographic camera, viewer +z). Coordinates
// as in .dome files (origin at the image centre on the object plane, y up, z toward the camera),
// in units of `imageWidth`; each sphere rests on the object plane (its centre at height r).

/// One sphere's circle and its highlight in each photo (photo i = light i).
struct SphereHighlights {
    Circle circle;
    std::vector<Highlight> highlights;
};

/// The ray of a highlight: from the point of the sphere that reflects the lamp toward the
/// camera, along the reflected direction (unit).
struct LightRay {
    double origin[3] = {0, 0, 0}, direction[3] = {0, 0, 1};
};
/// The ray of highlight (hx, hy) on `sphere` in photos of width × height pixels that span
/// `imageWidth` on the object plane.
LightRay highlightRay(const Circle& sphere, double hx, double hy, int width, int height, double imageWidth);

/// A lamp from the rays of its highlights.
struct LampFromRays {
    bool found = false;
    Vec3 position;            ///< the least-squares point nearest to every ray
    double missDistance = 0;  ///< largest distance from `position` to a ray, same units
    int rays = 0;             ///< spheres that showed the highlight
    std::string reason;       ///< why not found
};

/// Per light i: the point nearest (least squares) to the rays of its highlights on every sphere
/// (those where it was found). Not found, with the reason: fewer than 2 rays, rays so nearly
/// parallel that the point is undetermined (they meet at more than 1000 image widths), a point
/// behind a sphere or at or below the object plane, or rays that miss the point by more than
/// `maxMiss` × its distance from the image centre ("the rays do not meet").
std::vector<LampFromRays> lampsFromSpheres(std::span<const SphereHighlights> spheres, int width, int height,
                                           double imageWidth, double maxMiss = 0.02);

/// An 8-bit RGB picture for checking several spheres: the per-pixel maximum of all photos
/// (dimmed), each circle in green, each found highlight as a red cross labelled with its light
/// index, and each highlight's ray drawn (cyan) in the image plane toward the lamp found.
Image8 spheresDiagnostic(std::span<const ImageView> photos, std::span<const SphereHighlights> spheres,
                         std::span<const LampFromRays> lamps, double imageWidth);

}  // namespace ptm
