// SPDX-License-Identifier: Apache-2.0
#pragma once
/// @file fit.hpp
/// Fitting PTMs from photographs taken under known light directions (see docs/fitting.md).
///
/// The core takes pixels, not files: photos are handed over as ImageView (ptm/image.hpp: 8/16-bit or float,
/// gray or colour, RGB or BGR, any row stride), whole or as bands of rows.
///
/// Model: per pixel the biquadratic L(lu,lv) = a0·lu² + a1·lv² + a2·lu·lv + a3·lu + a4·lv + a5.
///  - RGB: one least-squares polynomial per channel (the pseudo-inverse of the N×6 design matrix,
///    computed once, times the samples).
///  - LRGB: colour C and polynomial a minimising Σ_i |I_i − C·L_i|² over the images (the exact
///    bilinear optimum, computed from the RGB fit in closed form); C is scaled so its largest
///    component is 1 and L carries the brightness, which keeps the coefficients of dark pixels
///    small (see docs/fitting.md, "The LRGB split").

#include <cstddef>
#include <cstdint>
#include <array>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "ptm/exec.hpp"
#include "ptm/image.hpp"
#include "ptm/model.hpp"

namespace ptm {

/// Lamps near the object (a dome, a hand-held lamp): each photo's light is a point, so every pixel
/// sees it from its own direction and at its own distance d. Coordinates: the object plane's
/// origin at the image centre, x to the image's right, y to its top, z toward the camera; any
/// unit, the same for all fields (relight's .dome files use mm). Per pixel and photo the fit
/// uses the direction from the pixel to the lamp and multiplies the sample by (d/d₀)², i.e.
/// divides out the irradiance falloff (d₀/d)², with d₀² the mean over the lamps of the squared
/// distance from the image centre (so the overall level stays that of the photos).
struct NearLights {
    std::vector<Vec3> positions;  ///< one lamp per photo, in the photos' order
    double imageWidth = 0;        ///< physical width of the photos (the distance between their left and right edges)
    double planeHeight = 0;       ///< z of the object plane (the pixels lie on it)
};

/// Checks near lights for `count` photos: that many positions, a positive finite image width,
/// every lamp finite and above the object plane, and the directions
/// seen from the image's centre and corners a usable light set (checkLights). Throws ptm::Error
/// naming the light.
void checkNearLights(const NearLights& lights, std::size_t count, int width, int height);
/// The direction of each lamp seen from the image centre (what a distant-light fit would use).
std::vector<Vec3> nearLightDirections(const NearLights& lights);

/// Fitting options.
struct FitOptions {
    Kind kind = Kind::Lrgb;
    /// Leave out, per pixel, the `trimDark` darkest and `trimBright` brightest samples (by
    /// luminance) — shadows and highlights — and fit the rest (weighted least squares, a 6×6
    /// solve per pixel). Needs all N samples of a pixel at once: use Fitter::addAll.
    int trimDark = 0, trimBright = 0;
    /// Convert sRGB-encoded samples to linear light before fitting (default: fit the encoding).
    bool linearize = false;
    /// Optional per-image gain (size N or empty): sample i is multiplied by gain[i] (light
    /// intensity normalisation, see whitePatchGains).
    std::vector<float> gains;
    /// Optional per-image RGB gains (size N or empty; relight's ledAdjust: lamps of different
    /// colours): channel c of colour image i is multiplied by colourGains[i][c]. Gray images
    /// ignore them.
    std::vector<std::array<float, 3>> colourGains;
    /// Lamps at finite distance (see NearLights); empty = distant lights, the Fitter's `lights`
    /// directions for every pixel. With near lights, Fitter's `lights` only give the count.
    std::optional<NearLights> nearLights;
    Exec exec;
};

/// Checks that `lights` can determine a biquadratic: at least 6, finite, unit length after
/// normalisation, z > 0, no duplicates, not on one line or one circle (rank-deficient design
/// matrix) and a condition number below 1e5. Throws ptm::Error naming the offending light(s).
/// Returns the normalised lights.
std::vector<Vec3> checkLights(std::span<const Vec3> lights);

/// Streaming fitter. Memory: the output PTM (allocated when the first rows arrive, so callers can
/// overlap that with decoding) plus, for each band of rows that has been started
/// but not completed by all N images, 6·channels floats per pixel (untrimmed) — so feeding the
/// images band by band (all N images' rows y..y+bandRows, then the next band) keeps memory
/// independent of N and of the image height; feeding whole images one after another needs
/// 6·channels floats per pixel for the whole image.
class Fitter {
public:
    /// Validates everything before any work (ptm::Error): size, lights (checkLights), trim
    /// counts (N − trimDark − trimBright ≥ 6), gains size.
    Fitter(int width, int height, std::span<const Vec3> lights, FitOptions options = {});
    ~Fitter();
    Fitter(Fitter&&) noexcept;
    Fitter& operator=(Fitter&&) noexcept;

    /// Rows per internal band (so callers can feed bands that align with it).
    int bandRows() const noexcept;
    int width() const noexcept;
    int height() const noexcept;
    int lightCount() const noexcept;

    /// Adds rows [y0, y0 + rows.height) of image `index` (0..N−1). Any order; each row of each
    /// image exactly once. Not available with trimming (throws).
    void add(int index, const ImageView& rows, int y0 = 0);
    /// Adds rows [y0, y0 + h) of all N images at once (views[i] = image i, all the same size).
    /// The fast path: registers accumulate all N samples of a pixel; required for trimming.
    void addAll(std::span<const ImageView> views, int y0 = 0);
    /// The fitted PTM. Throws if some image rows were never added.
    Ptm finish();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// One call: all images in memory (views[i] under lights[i]).
Ptm fitPtm(std::span<const ImageView> images, std::span<const Vec3> lights, const FitOptions& options = {});

/// A pixel rectangle.
struct Rect {
    int x = 0, y = 0, width = 0, height = 0;
};
/// Mean sample value (all channels) of `region` in `image`. Throws when it is outside.
double regionMean(const ImageView& image, const Rect& region, bool linearize = false);
/// Per-image light-intensity gains from the means of a reference patch that is matte, flat and
/// faces the camera (a white card): it reads E_i·ρ·lz_i under a light of intensity E_i, so
/// gain_i = Ē / E_i with E_i = mean_i / lz_i and Ē their mean (overall level kept). Throws when
/// the patch is black in some image. For linear-light fits, measure means with linearize = true.
std::vector<float> gainsFromMeans(std::span<const double> regionMeans, std::span<const Vec3> lights);

/// Fit quality: the PTM relit at each input light against the photo, in the fit's encoding
/// (units: [0,1] samples; ×255 for 8-bit levels).
struct FitReport {
    std::vector<double> imageRmse;        ///< per image
    std::vector<double> leaveOneOutRmse;  ///< per image: error of image i predicted by a fit without it
    double rmse = 0;                      ///< over all images, pixels and channels
    double leaveOneOutTotal = 0;
    std::vector<float> errorImage;  ///< per pixel RMS over images and channels (if requested)
    int width = 0, height = 0;
};

/// Streams the photos a second time (any order, whole or in bands) against a fitted PTM.
/// Leave-one-out is in closed form with the hat matrix H = A·pinv(A): for the linear RGB fit the
/// residual of image i without it is e_i / (1 − h_ii), exactly; for LRGB the colour is held fixed
/// (it changes little when one of N images goes) and the luminance, then linear, gets the same
/// correction. Needs N ≥ 7 and is not available for trimmed fits (their weights vary per pixel).
class FitEvaluator {
public:
    FitEvaluator(const Ptm& ptm, std::span<const Vec3> lights, const FitOptions& options, bool leaveOneOut,
                 bool errorImage);
    ~FitEvaluator();
    FitEvaluator(const FitEvaluator&) = delete;
    FitEvaluator& operator=(const FitEvaluator&) = delete;
    void add(int index, const ImageView& rows, int y0 = 0);
    FitReport report() const;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// One call over in-memory images.
FitReport evaluateFit(const Ptm& ptm, std::span<const ImageView> images, std::span<const Vec3> lights,
                      const FitOptions& options, bool leaveOneOut = false, bool errorImage = false);

}  // namespace ptm
